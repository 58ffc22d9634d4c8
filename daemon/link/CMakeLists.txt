# The host's board link: one serial port per board on Boost.Asio, sessions, retries, offline
# detection and reconnection (board_link), the same for one caller that waits (blocking_client),
# and the machine's serial ports (libserialport). Shared by ahrsd, the benches and the tests.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)

add_library(ahrs_link STATIC src/blocking_client.cpp src/board_link.cpp src/board_link_port.cpp
                             src/link_estimator.cpp src/link_names.cpp src/ports.cpp)
target_include_directories(ahrs_link PUBLIC include)
target_link_libraries(ahrs_link PUBLIC ahrs_error ahrs_protocol Boost::headers Threads::Threads
                                PRIVATE PkgConfig::SERIALPORT)
