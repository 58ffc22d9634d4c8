# The board's firmware application against small fake hardware (fakes.hpp).
ahrs_test(firmware_tests
  SOURCES store_test.cpp heading_test.cpp
  LIBS ahrs_app)
