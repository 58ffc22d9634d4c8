# Host estimators (RLS and Levenberg-Marquardt) in double precision with Eigen. Host only: the
# board runs the GA of firmware/core, these check and complement it.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
add_library(ahrs_estimators STATIC
  src/common.cpp src/rls.cpp src/ellipsoid.cpp src/lm.cpp src/lm_noise.cpp src/yaw_vertical.cpp)
target_include_directories(ahrs_estimators PUBLIC include PRIVATE src)
target_link_libraries(ahrs_estimators PUBLIC ahrs_error nlohmann_json::nlohmann_json ahrs_core PRIVATE Eigen3::Eigen)
