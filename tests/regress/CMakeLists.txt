# Regression tests, one folder per bug found by trying the product as a hostile user or a
# fuzzer would: NNN-short-name/ holds the inputs that showed the bug (bytes, files, requests)
# and a test that failed before the fix. common/ has what the daemon ones share.
file(GLOB regress_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9]*)
list(SORT regress_dirs)

# regress_daemon_test(name SOURCES...): a test with the real ahrsd, ahrsctl and ahrs-emu.
function(regress_daemon_test name)
  daemon_e2e_test(${name} SOURCES ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/common)
  target_compile_definitions(${name} PRIVATE REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endfunction()

foreach(dir ${regress_dirs})
  add_subdirectory(${dir})
endforeach()
