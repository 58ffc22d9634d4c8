# GoogleTest suites and end-to-end tests, one folder per component, all registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# ahrs_test(name SOURCES... LIBS...): a GoogleTest binary whose cases CTest lists one by one.
function(ahrs_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    AHRS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" AHRS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# The tests' temporary directories (common/temp_dir.hpp).
add_library(ahrs_test_tempdir STATIC common/temp_dir.cpp)
target_include_directories(ahrs_test_tempdir PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(ahrs_test_tempdir PUBLIC GTest::gtest)

# tests/daemon's harness (temporary directories from common/, processes, the real ahrs-emu,
# ahrsd and ahrsctl:
# their paths in AHRS_EMU_BIN, AHRSD_BIN and AHRSCTL_BIN, built first), for the emulator's and
# tests/qemu's end-to-end tests.
find_package(nlohmann_json REQUIRED)
add_library(ahrs_e2e_harness STATIC daemon/harness.cpp)
target_include_directories(ahrs_e2e_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
target_link_libraries(ahrs_e2e_harness PUBLIC ahrs_test_tempdir nlohmann_json::nlohmann_json
                                              GTest::gtest)
target_compile_definitions(ahrs_e2e_harness PUBLIC
  AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
  AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
add_dependencies(ahrs_e2e_harness ahrs-emu ahrsd ahrsctl)

# daemon_e2e_test(name SOURCES... LIBS...): an ahrs_test on that harness.
function(daemon_e2e_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  ahrs_test(${name} SOURCES ${T_SOURCES} LIBS ${T_LIBS} ahrs_e2e_harness)
endfunction()

# Board side: core, protocol, firmware (the App on an in-memory board), emulator, QEMU images;
# host side: hostcal, estimators, fastga, link, daemon, magcal, swing, wmm, export, station;
# the product as a whole: install, readme, regress (one folder per fixed bug), fuzz.
foreach(dir core protocol firmware emu qemu stm32f405
            hostcal estimators fastga link daemon magcal swing wmm export
            station station_store station_report
            install readme regress fuzz)
  add_subdirectory(${dir})
endforeach()
