# The calibration in the forms other software reads: ArduPilot and PX4 parameter files and a C
# header (json is the project's own result). Host only; Eigen stays inside the sources.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
add_library(ahrs_export STATIC src/symmetric.cpp src/formats.cpp)
target_include_directories(ahrs_export PUBLIC include)
target_link_libraries(ahrs_export PUBLIC ahrs_hostcal PRIVATE Eigen3::Eigen fmt::fmt)
