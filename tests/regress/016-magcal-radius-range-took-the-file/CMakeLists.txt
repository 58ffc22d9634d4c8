ahrs_test(regress_016_magcal_radius_range SOURCES test.cpp)
target_include_directories(regress_016_magcal_radius_range PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/../../magcal)
target_compile_definitions(regress_016_magcal_radius_range PRIVATE
  MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(regress_016_magcal_radius_range magcal)
