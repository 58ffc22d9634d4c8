# README.md's ```sh blocks run as written, against this build's programs.
ahrs_test(readme_test SOURCES readme_test.cpp)
foreach(t magcal ahrsd ahrsctl ahrs-emu)
  add_dependencies(readme_test ${t})
endforeach()

# README's first command, scripts/demo, on this build (the readme test skips it because it runs
# scripts/setup): emulator, on-device calibration, verify, store, before/after, exit 0. Not in
# the sanitizer build, which has no other use for the minute it takes there.
if(NOT AHRS_SANITIZE)
  add_test(NAME scripts_demo COMMAND ${PROJECT_SOURCE_DIR}/scripts/demo --build ${PROJECT_BINARY_DIR})
  set_tests_properties(scripts_demo PROPERTIES TIMEOUT 300)
  # Ctrl-C in the middle of it: exit 130 at once, both programs stopped.
  add_test(NAME scripts_demo_interrupted
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/demo_interrupted.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(scripts_demo_interrupted PROPERTIES TIMEOUT 180)
endif()
