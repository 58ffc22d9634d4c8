# magcal, the offline calibration tool. The commands live in a library so tests can call the
# method dispatcher directly as well as the real binary.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_library(ahrs_magcal STATIC methods.cpp simulate.cpp fit.cpp quality_report.cpp
            location.cpp
            export_option.cpp)
target_include_directories(ahrs_magcal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrs_magcal PUBLIC ahrs_hostcal ahrs_core ahrs_sim CLI11::CLI11
                      PRIVATE fmt::fmt)
target_link_libraries(ahrs_magcal PRIVATE ahrs_estimators)  # --method rls|lm
target_link_libraries(ahrs_magcal PUBLIC ahrs_wmm)  # --location
target_link_libraries(ahrs_magcal PRIVATE ahrs_export)      # --format
add_executable(magcal main.cpp)
target_link_libraries(magcal PRIVATE ahrs_magcal)
install(TARGETS magcal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
