# The compass swing: circular statistics, deviation coefficients, reference tables, NMEA 0183
# (the sentence parser, and the live reference compass on a serial port on Boost.Asio).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
add_library(ahrs_swing STATIC src/swing.cpp src/nmea.cpp src/nmea_source.cpp)
target_include_directories(ahrs_swing PUBLIC include)
target_link_libraries(ahrs_swing PUBLIC ahrs_error Boost::headers PRIVATE Eigen3::Eigen)
