ahrs_test(regress_008_csv_preamble_control_bytes SOURCES test.cpp LIBS ahrs_hostcal)
target_compile_definitions(regress_008_csv_preamble_control_bytes PRIVATE
  REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
