# On-board cost of the GA: the Cortex-M4F image under QEMU (-icount shift=3), driven over its
# pty by the daemon's link (ahrs/link/blocking_client.hpp); see bench/README.md. The library
# (QEMU as a child process, presets, download and replay) is shared with tests/qemu.
include(firmware_image.cmake)
find_package(CLI11 REQUIRED)

add_library(ahrs_onboard STATIC qemu_process.cpp replay.cpp)
target_include_directories(ahrs_onboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrs_onboard PUBLIC ahrs_link ahrs_protocol ahrs_app ahrs_core ahrs_fastga
                                           ahrs_replay ahrs_physics)
target_compile_definitions(ahrs_onboard PUBLIC AHRS_RUN_QEMU="${AHRS_RUN_QEMU}"
                                               AHRS_FIRMWARE_ELF="${AHRS_FIRMWARE_ELF}"
                                               AHRS_STM32_FIRMWARE_ELF="${AHRS_STM32_FIRMWARE_ELF}")

add_executable(ahrs-onboard-bench main.cpp)
target_link_libraries(ahrs-onboard-bench PRIVATE ahrs_onboard CLI11::CLI11)
if(AHRS_FIRMWARE_TARGET)
  add_dependencies(ahrs-onboard-bench ${AHRS_FIRMWARE_TARGET})
endif()
