# The station's batch report from a batch folder built of real daemon output (fixture/: one
# emulated board's dataset.csv, calibration.json and swing.csv from ahrsd + ahrs-emu), rendered
# in headless Chromium.
find_package(nlohmann_json REQUIRED)
ahrs_test(station_report_test SOURCES report_test.cpp
          LIBS ahrs_station_report ahrs_station_store nlohmann_json::nlohmann_json)
target_compile_definitions(station_report_test PRIVATE
  STATION_BIN="$<TARGET_FILE:ahrs-station>"
  STATION_REPORT_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/fixture")
add_dependencies(station_report_test ahrs-station)
