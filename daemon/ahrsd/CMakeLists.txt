# ahrsd: the host daemon (boards on serial ports, control socket, run records). Host code: the
# STL and exceptions are fine here; everything runs on one Boost.Asio io_context.
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CLI11 REQUIRED)

# Everything but main(), as a library so tests/daemon can test its parts.
add_library(ahrsd_core STATIC
  board.cpp control.cpp commands.cpp cmd_board.cpp cmd_stream.cpp cmd_calibrate.cpp
  cmd_calibrate_host.cpp cmd_verify.cpp cmd_swing.cpp daemon.cpp gates.cpp json_msg.cpp logging.cpp options.cpp
  plausibility.cpp records.cpp replay.cpp request.cpp run_files.cpp stable_port.cpp)
target_include_directories(ahrsd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrsd_core PUBLIC ahrs_link ahrs_hostcal ahrs_fastga ahrs_replay ahrs_estimators
                      ahrs_swing ahrs_wmm ahrs_app ahrs_core ahrs_protocol spdlog::spdlog nlohmann_json::nlohmann_json
                      SQLite::SQLite3 CLI11::CLI11)
# GCC 12 warns about Asio's coroutine frames, whose operator new and delete do match (a known
# false positive of -Wmismatched-new-delete with C++20 coroutines).
target_compile_options(ahrsd_core PUBLIC -Wno-mismatched-new-delete)
# Asio, JSON and spdlog are most of every file's compile time: parse them once.
target_precompile_headers(ahrsd_core PRIVATE <utility> <boost/asio.hpp> <nlohmann/json.hpp>
                          <spdlog/spdlog.h>)

add_executable(ahrsd main.cpp)
target_link_libraries(ahrsd PRIVATE ahrsd_core)
install(TARGETS ahrsd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
