# Host calibration library shared by magcal and the daemon: CSV input, conversion to the core's
# Dataset, normalisation, conversion of genes back to input units, the truth and result JSON.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
add_library(ahrs_hostcal STATIC
  src/atomic_file.cpp src/csv.cpp src/dataset.cpp src/correction.cpp src/truth.cpp
  src/result.cpp src/utc_time.cpp)
target_include_directories(ahrs_hostcal PUBLIC include)
target_link_libraries(ahrs_hostcal PUBLIC ahrs_error ahrs_core nlohmann_json::nlohmann_json
                      PRIVATE Eigen3::Eigen fmt::fmt)
