# The Cortex-M4F image under QEMU (scripts/run-qemu), end to end through the real ahrsd and
# ahrsctl, and the port's portable parts on the host. QEMU is installed by scripts/setup: a
# missing QEMU fails the tests, never skips them.
include(${PROJECT_SOURCE_DIR}/bench/onboard/firmware_image.cmake)

# Portable pieces of the Cortex-M ports (firmware/ports/common: boot arguments, interrupt/main-loop
# ring), on the host.
ahrs_test(qemu_port_test SOURCES port_test.cpp LIBS ahrs_port_common)

if(NOT AHRS_FIRMWARE_ELF STREQUAL "")
  # scripts/run-qemu itself: bad options refused, a clean stop (seconds each).
  ahrs_test(qemu_run_qemu_test SOURCES run_qemu_test.cpp LIBS ahrs_onboard ahrs_test_tempdir)
  if(AHRS_FIRMWARE_TARGET)
    add_dependencies(qemu_run_qemu_test ${AHRS_FIRMWARE_TARGET})
  endif()

  # ahrsd + ahrsctl on the QEMU boards, with the daemon tests' harness, once per machine. Not
  # through ahrs_test: these cases get their own label and a timeout that fits them (each takes
  # well under a minute; a hang fails at 240 s instead of 600).
  function(qemu_e2e_test name)
    add_executable(${name} daemon_e2e_test.cpp qemu_harness.cpp)
    target_link_libraries(${name} PRIVATE ahrs_e2e_harness GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE ${ARGN}
      AHRS_RUN_QEMU="${AHRS_RUN_QEMU}" AHRS_FIRMWARE_ELF="${AHRS_FIRMWARE_ELF}")
    if(AHRS_FIRMWARE_TARGET)
      add_dependencies(${name} ${AHRS_FIRMWARE_TARGET})
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 LABELS qemu)
  endfunction()
  qemu_e2e_test(qemu_daemon_e2e_test)
  # The STM32F405 image on netduinoplus2: the same cases, shorter (300 samples, 200
  # generations) to keep CI time; the sensor model carries "+hsi" because QEMU does not model
  # the RCC, so the clock tree's fallback is what `info` must show.
  if(NOT AHRS_STM32_FIRMWARE_ELF STREQUAL "")
    qemu_e2e_test(stm32_qemu_e2e_test AHRS_E2E_MACHINE="netduinoplus2"
      AHRS_E2E_ELF="${AHRS_STM32_FIRMWARE_ELF}" AHRS_E2E_SUITE=Stm32QemuE2E
      AHRS_E2E_MODEL="emu-rouv+hsi" AHRS_E2E_SERIAL="F405" AHRS_E2E_SAMPLES=300
      AHRS_E2E_GENERATIONS=200)
  endif()
else()
  message(STATUS "tests/qemu: no Cortex-M4F image in this build (AHRS_CROSS_FIRMWARE off, no "
                 "AHRS_FIRMWARE_ELF): the QEMU end-to-end tests are not registered")
endif()
