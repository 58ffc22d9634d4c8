# libFuzzer harnesses, built only in the fuzz configuration (scripts/fuzz: clang, AHRS_FUZZ=ON,
# AHRS_SANITIZE=ON, in build-fuzz). Each harness NAME is fuzz_NAME.cpp with its seed corpus in
# corpus/NAME/; CTest runs each for AHRS_FUZZ_SECONDS on a scratch copy of its corpus.
if(NOT AHRS_FUZZ)
  return()
endif()
set(AHRS_FUZZ_SECONDS 20 CACHE STRING "seconds each harness runs under CTest")

find_package(nlohmann_json REQUIRED)
set(harnesses frame board request csv nmea json)
add_custom_target(fuzz_all)
foreach(h ${harnesses})
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${h})
  add_test(NAME fuzz_${h}
           COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" -max_total_time=${AHRS_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 \"$1\" \"$2\""
                   $<TARGET_FILE:fuzz_${h}> ${CMAKE_CURRENT_BINARY_DIR}/scratch/${h}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  set_tests_properties(fuzz_${h} PROPERTIES TIMEOUT 600)
endforeach()
target_link_libraries(fuzz_frame PRIVATE ahrs_protocol)
target_link_libraries(fuzz_board PRIVATE ahrs_app ahrs_protocol)
target_include_directories(fuzz_board PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)
target_sources(fuzz_request PRIVATE ${PROJECT_SOURCE_DIR}/daemon/ahrsd/request.cpp)
target_include_directories(fuzz_request PRIVATE ${PROJECT_SOURCE_DIR}/daemon/ahrsd)
target_link_libraries(fuzz_request PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(fuzz_csv PRIVATE ahrs_hostcal)
target_link_libraries(fuzz_nmea PRIVATE ahrs_swing)
target_link_libraries(fuzz_json PRIVATE ahrs_hostcal nlohmann_json::nlohmann_json)
