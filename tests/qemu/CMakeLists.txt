# The Cortex-M4F image under QEMU (scripts/run-qemu), end to end through the real ahrsd and
# ahrsctl, and the port's portable parts on the host. QEMU is installed by scripts/setup: a
# missing QEMU fails the tests, never skips them.
include(${PROJECT_SOURCE_DIR}/bench/onboard/firmware_image.cmake)

# Portable pieces of firmware/ports/mps2 (boot arguments, interrupt/main-loop ring), on the host.
ahrs_test(qemu_port_test SOURCES port_test.cpp ${PROJECT_SOURCE_DIR}/firmware/ports/mps2/boot_args.cpp
          LIBS)
target_include_directories(qemu_port_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/ports/mps2)

if(NOT AHRS_FIRMWARE_ELF STREQUAL "")
  # scripts/run-qemu itself: bad options refused, a clean stop (seconds each).
  ahrs_test(qemu_run_qemu_test SOURCES run_qemu_test.cpp LIBS ahrs_onboard)
  if(AHRS_FIRMWARE_TARGET)
    add_dependencies(qemu_run_qemu_test ${AHRS_FIRMWARE_TARGET})
  endif()

  # ahrsd + ahrsctl on the QEMU board, with the daemon tests' harness. Not through ahrs_test:
  # these cases get their own label and a timeout that fits them (each takes well under a
  # minute; a hang fails at 240 s instead of 600).
  if(TARGET ahrsd AND TARGET ahrsctl AND TARGET ahrs-emu)
    find_package(nlohmann_json REQUIRED)
    add_executable(qemu_daemon_e2e_test daemon_e2e_test.cpp qemu_harness.cpp
                   ${PROJECT_SOURCE_DIR}/tests/daemon/harness.cpp)
    target_include_directories(qemu_daemon_e2e_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
    target_link_libraries(qemu_daemon_e2e_test PRIVATE nlohmann_json::nlohmann_json
                          GTest::gtest GTest::gtest_main)
    target_compile_definitions(qemu_daemon_e2e_test PRIVATE
      AHRS_RUN_QEMU="${AHRS_RUN_QEMU}" AHRS_FIRMWARE_ELF="${AHRS_FIRMWARE_ELF}"
      AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
      AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
    add_dependencies(qemu_daemon_e2e_test ahrs-emu ahrsd ahrsctl)
    if(AHRS_FIRMWARE_TARGET)
      add_dependencies(qemu_daemon_e2e_test ${AHRS_FIRMWARE_TARGET})
    endif()
    gtest_discover_tests(qemu_daemon_e2e_test DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 240 LABELS qemu)
  endif()
endif()
