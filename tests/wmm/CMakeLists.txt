# The World Magnetic Model against NOAA's published test points (daemon/wmm/data).
ahrs_test(wmm_test SOURCES wmm_test.cpp LIBS ahrs_wmm)
