# Sensor simulation: the paper's magnetometer generator (section 5), in portable code so the
# emulator and the board's self-test can use it too. Not on the GA path, so libm is allowed here.
add_library(ahrs_sim STATIC src/mag_sim.cpp src/vehicle_sim.cpp)
target_include_directories(ahrs_sim PUBLIC include)
target_link_libraries(ahrs_sim PUBLIC ahrs_core)
ahrs_portable(ahrs_sim)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(ahrs_sim PRIVATE m)
endif()
