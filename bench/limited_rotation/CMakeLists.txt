# Issue 9's benchmark: heading error of every method on a vehicle that cannot tumble.
# Run: build/bench/limited_rotation/limited_rotation [--seeds 10] [--lambda 64] (about 10 s);
# --quick is the CTest smoke case (tests/estimators).
find_package(CLI11 REQUIRED)
add_executable(limited_rotation main.cpp scenario.cpp)
target_link_libraries(limited_rotation PRIVATE ahrs_core ahrs_fastga ahrs_sim ahrs_hostcal
                      ahrs_estimators CLI11::CLI11)
# Smoke case: runs and prints its table (figures are not asserted; the targets are in the report).
add_test(NAME limited_rotation_quick COMMAND limited_rotation --quick)
set_tests_properties(limited_rotation_quick PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "yaw-only +lm-reduced +[0-9]+/1 ")
