# The Cortex-M4F image under QEMU, end to end over its pty (scripts/run-qemu), and the port's
# portable parts on the host. QEMU is installed by scripts/setup: a missing QEMU fails the tests.
include(${PROJECT_SOURCE_DIR}/bench/onboard/firmware_image.cmake)

# Portable pieces of firmware/ports/mps2 (boot arguments, interrupt/main-loop ring), on the host.
ahrs_test(qemu_port_test SOURCES port_test.cpp ${PROJECT_SOURCE_DIR}/firmware/ports/mps2/boot_args.cpp
          LIBS)
target_include_directories(qemu_port_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/ports/mps2)

if(NOT AHRS_FIRMWARE_ELF STREQUAL "")
  ahrs_test(qemu_e2e_test SOURCES e2e_test.cpp run_qemu_test.cpp LIBS ahrs_onboard)
  if(AHRS_FIRMWARE_TARGET)
    add_dependencies(qemu_e2e_test ${AHRS_FIRMWARE_TARGET})
  endif()
endif()
