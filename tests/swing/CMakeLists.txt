ahrs_test(swing_tests SOURCES deviation_test.cpp nmea_test.cpp nmea_source_test.cpp LIBS ahrs_swing)
