ahrs_test(regress_006_magcal_error_messages SOURCES test.cpp LIBS ahrs_hostcal)
target_compile_definitions(regress_006_magcal_error_messages PRIVATE
  REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
