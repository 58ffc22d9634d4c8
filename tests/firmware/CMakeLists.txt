# The board's firmware application against small fake hardware (fakes.hpp) and a minimal host
# on the protocol library (host.hpp).
ahrs_test(firmware_tests
  SOURCES store_test.cpp heading_test.cpp app_link_test.cpp app_stream_test.cpp document_conformance_test.cpp
          app_calibration_test.cpp app_control_test.cpp quality_test.cpp coverage_test.cpp
          core_gates_test.cpp app_refine_test.cpp
  LIBS ahrs_app)
