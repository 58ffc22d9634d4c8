# The host calibration library (CSV, dataset conversion, units, truth and result JSON) and the
# paper's simulator it is checked against.
ahrs_test(hostcal_test
  SOURCES csv_test.cpp preamble_test.cpp dataset_test.cpp correction_test.cpp truth_test.cpp sim_test.cpp
          utc_time_test.cpp atomic_file_test.cpp
  LIBS ahrs_hostcal ahrs_sim ahrs_core)
