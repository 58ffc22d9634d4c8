ahrs_test(core_tests
  SOURCES pcg32_test.cpp model_test.cpp normalise_test.cpp ga_test.cpp guards_test.cpp
          accel_test.cpp refine_test.cpp vertical_test.cpp
  LIBS ahrs_core ahrs_estimators)
