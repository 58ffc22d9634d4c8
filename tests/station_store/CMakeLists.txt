# The station's results stores: SQLite (a temporary file) and PostgreSQL (a real server started
# by the test in a temporary directory).
find_package(SQLite3 REQUIRED)
ahrs_test(station_sqlite_store_test SOURCES sqlite_store_test.cpp
          LIBS ahrs_station_store SQLite::SQLite3)
target_include_directories(station_sqlite_store_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/station/src)

# The spool in front of a store, with a store that fails on demand.
ahrs_test(station_spool_test SOURCES spool_test.cpp LIBS ahrs_station_store)
target_include_directories(station_spool_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/station/src)

# PostgreSQL: a server of Debian's postgresql package started by the test (pg_server.cpp).
add_executable(station_store_writer writer.cpp)
target_link_libraries(station_store_writer PRIVATE ahrs_station_store)
ahrs_test(station_pg_store_test SOURCES pg_store_test.cpp pg_server.cpp LIBS ahrs_station_store)
target_include_directories(station_pg_store_test PRIVATE ${PROJECT_SOURCE_DIR}/daemon/station/src)
target_compile_definitions(station_pg_store_test PRIVATE
  STATION_STORE_WRITER="$<TARGET_FILE:station_store_writer>")
add_dependencies(station_pg_store_test station_store_writer)
