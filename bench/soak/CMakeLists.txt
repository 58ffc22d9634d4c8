# The soak (bench/README.md, "Soak"): bench/soak/run, N emulated boards on one ahrsd under link
# faults, kill -9 of emulators and of ahrsd, and hostile clients. The short version below runs
# in CTest (so in scripts/test) and fails on any violation it reports (exit 1). Not in the
# sanitizer build: its allocator makes the RSS figures meaningless and the run too slow.
if(NOT AHRS_SANITIZE)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME soak_short
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run --build ${PROJECT_BINARY_DIR}
                   --boards 3 --duration 150 --emu-kill-every 20 --daemon-kill-every 60
                   --client-every 1 --sample-every 5 --seed 2)
  set_tests_properties(soak_short PROPERTIES TIMEOUT 1200 RUN_SERIAL TRUE)
endif()
