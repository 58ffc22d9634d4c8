ahrs_test(estimators_test
  SOURCES lm_test.cpp rls_test.cpp ellipsoid_test.cpp guards_test.cpp simulate.cpp
  LIBS ahrs_estimators ahrs_core)
