ahrs_test(regress_005_nmea_heading_out_of_range SOURCES test.cpp LIBS ahrs_swing)
target_compile_definitions(regress_005_nmea_heading_out_of_range PRIVATE
  REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
