# The production station: its results stores (SQLite, PostgreSQL, the local spool) and the batch
# report. The schema is the numbered SQL files in migrations/, compiled into the library.
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

file(GLOB station_migrations CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
list(SORT station_migrations)
string(REPLACE ";" "|" station_migrations_arg "${station_migrations}")
set(station_migrations_cpp ${CMAKE_CURRENT_BINARY_DIR}/migrations_embedded.cpp)
add_custom_command(
  OUTPUT ${station_migrations_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${station_migrations_cpp} "-DFILES=${station_migrations_arg}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${station_migrations} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding the station's schema migrations" VERBATIM)

# The results stores behind ResultStore (include/ahrs/station/store.hpp) and the spool in
# front of them (spool.hpp).
add_library(ahrs_station_store STATIC
  src/fields.cpp src/result_json.cpp src/migrations.cpp src/store_sql.cpp src/sqlite_store.cpp
  src/pg_store.cpp src/spool_store.cpp src/open_store.cpp
  ${station_migrations_cpp})
target_include_directories(ahrs_station_store PUBLIC include PRIVATE src)
target_link_libraries(ahrs_station_store PUBLIC ahrs_error nlohmann_json::nlohmann_json
                      PRIVATE ahrs_hostcal SQLite::SQLite3 PkgConfig::LIBPQ spdlog::spdlog)

# The batch report (report.hpp): station_report.py draws it with matplotlib; installed with the
# program, found beside it (BIN/../share/ahrsbench).
add_library(ahrs_station_report STATIC src/report.cpp)
target_include_directories(ahrs_station_report PUBLIC include)
target_link_libraries(ahrs_station_report PUBLIC ahrs_error)
target_compile_definitions(ahrs_station_report PRIVATE
  AHRS_STATION_REPORT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/station_report.py")
install(PROGRAMS station_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/ahrsbench)

# The station's flow (profile, per-board steps, console, batch folder) and ahrs-station, a
# client of ahrsd's control socket (ahrsctl's client library).
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)  # the profile's sha256
find_package(Threads REQUIRED)
add_library(ahrs_station_flow STATIC profile.cpp verdict.cpp console.cpp batch_files.cpp
                                     flow.cpp batch.cpp history.cpp)
target_include_directories(ahrs_station_flow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrs_station_flow PUBLIC ahrs_station_store ahrsctl_client ahrs_hostcal
                      nlohmann_json::nlohmann_json PRIVATE ahrs_wmm OpenSSL::Crypto Threads::Threads)
add_executable(ahrs-station main.cpp)
target_link_libraries(ahrs-station PRIVATE ahrs_station_flow ahrs_station_report CLI11::CLI11)
install(TARGETS ahrs-station RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
