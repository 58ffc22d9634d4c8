# Sensor simulation for the host: the paper's magnetometer generator (section 5) and the
# vehicle simulator, behind magcal simulate, the benches and the tests. It sits beside the board's
# code because it is built on ahrs_core's model, but no board runs it (firmware/CMakeLists.txt
# adds it to host builds only), so libm is used freely; it is not on the GA path.
add_library(ahrs_sim STATIC src/mag_sim.cpp src/vehicle_sim.cpp)
target_include_directories(ahrs_sim PUBLIC include)
target_link_libraries(ahrs_sim PUBLIC ahrs_core)
ahrs_portable(ahrs_sim)
target_link_libraries(ahrs_sim PRIVATE m)
