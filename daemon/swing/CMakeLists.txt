# The compass swing: circular statistics, deviation coefficients, reference tables, NMEA 0183.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(ahrs_swing STATIC src/swing.cpp src/nmea.cpp)
target_include_directories(ahrs_swing PUBLIC include)
target_link_libraries(ahrs_swing PRIVATE Eigen3::Eigen)
