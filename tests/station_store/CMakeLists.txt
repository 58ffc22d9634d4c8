# The station's results stores: SQLite (a temporary file) and PostgreSQL (a real server started
# by the test in a temporary directory).
if(NOT TARGET ahrs_station_store)
  return()
endif()
find_package(SQLite3 REQUIRED)
ahrs_test(station_sqlite_store_test SOURCES sqlite_store_test.cpp
          LIBS ahrs_station_store SQLite::SQLite3)
target_include_directories(station_sqlite_store_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/station/src)
