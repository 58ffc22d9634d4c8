# The Cortex-M ports' boot-argument parser as a library: portable (libc only), linked into the
# QEMU images of the cross build and, in the host build, into tests/qemu's test of it. The rest of
# this folder (startup, semihosting, console, stack watch) is Cortex-M code each image compiles.
add_library(ahrs_port_common STATIC boot_args.cpp)
target_include_directories(ahrs_port_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ahrs_portable(ahrs_port_common)
