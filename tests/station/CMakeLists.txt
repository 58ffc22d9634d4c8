# The production station's flow: its profile and verdicts on their own, and a batch end to end
# (ahrs-station driving ahrsd over emulated boards on emulated fixtures, scripts/emu-fixture).
ahrs_test(station_flow_test SOURCES profile_test.cpp verdict_test.cpp store_select_test.cpp
          batch_files_test.cpp exit_codes_test.cpp
          LIBS ahrs_station_flow)
target_include_directories(station_flow_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/station_store)
daemon_e2e_test(station_e2e_test SOURCES e2e_test.cpp LIBS ahrs_station_flow)
target_compile_definitions(station_e2e_test PRIVATE AHRS_STATION_BIN="$<TARGET_FILE:ahrs-station>")
add_dependencies(station_e2e_test ahrs-station)

# README's station command, scripts/station-demo, on this build: 8 boards, the faulty one FAILs
# at verify, the others PASS (the script checks it and exits 0 then). Not in the sanitizer
# build, as scripts_demo.
if(NOT AHRS_SANITIZE AND TARGET ahrs-station)
  add_test(NAME scripts_station_demo COMMAND ${PROJECT_SOURCE_DIR}/scripts/station-demo --build ${PROJECT_BINARY_DIR})
  set_tests_properties(scripts_station_demo PROPERTIES TIMEOUT 600)
endif()
