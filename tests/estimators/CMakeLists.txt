ahrs_test(estimators_test
  SOURCES lm_test.cpp rls_test.cpp ellipsoid_test.cpp guards_test.cpp simulate.cpp
          lm_accel_test.cpp
  LIBS ahrs_estimators ahrs_core ahrs_sim)
# magcal fit --method ga|rls|lm through the real binary.
find_package(nlohmann_json 3 REQUIRED)
ahrs_test(estimators_magcal_test SOURCES magcal_methods_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(estimators_magcal_test PRIVATE MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(estimators_magcal_test magcal)
# The vertical axis of a yaw-only vehicle from the dip and a known inclination.
ahrs_test(estimators_yaw_vertical_test SOURCES yaw_vertical_test.cpp LIBS ahrs_estimators)
