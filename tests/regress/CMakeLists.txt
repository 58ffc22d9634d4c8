# Regression tests, one folder per bug found by trying the product as a hostile user or a
# fuzzer would: NNN-short-name/ holds the inputs that showed the bug (bytes, files, requests)
# and a test that failed before the fix. common/ has what the daemon ones share.
file(GLOB regress_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9]*)
list(SORT regress_dirs)

# regress_daemon_test(name SOURCES...): a test with the real ahrsd, ahrsctl and ahrs-emu.
function(regress_daemon_test name)
  find_package(nlohmann_json REQUIRED)
  ahrs_test(${name} SOURCES ${ARGN} ${PROJECT_SOURCE_DIR}/tests/daemon/harness.cpp
            LIBS nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon
                             ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/common)
  target_compile_definitions(${name} PRIVATE
    AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
    AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>" REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(${name} ahrs-emu ahrsd ahrsctl)
endfunction()

foreach(dir ${regress_dirs})
  add_subdirectory(${dir})
endforeach()
