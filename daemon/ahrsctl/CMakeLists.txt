# ahrsctl: the command-line client of ahrsd. Talks JSON over the control socket (POSIX, no
# Asio); lists serial ports itself with libserialport (ahrs_link's ports.cpp).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# The control socket's client, shared with the production station (daemon/station).
add_library(ahrsctl_client STATIC client.cpp)
target_include_directories(ahrsctl_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrsctl_client PUBLIC ahrs_error nlohmann_json::nlohmann_json)
add_executable(ahrsctl main.cpp progress.cpp cmd_board.cpp cmd_stream.cpp
                       cmd_calibrate.cpp cmd_swing.cpp out_files.cpp location.cpp cmd_export.cpp report.cpp)
target_link_libraries(ahrsctl PRIVATE ahrsctl_client ahrs_link ahrs_swing ahrs_wmm CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(ahrsctl PRIVATE ahrs_export)  # calibration --format
target_link_libraries(ahrsctl PRIVATE ahrs_core)  # the gene names and the GA's limits (headers)
install(TARGETS ahrsctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
