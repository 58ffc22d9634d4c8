# Sensor physics of the emulated board (earth field, distortion, noise, counts, motion). Portable:
# the host emulator and the Cortex-M4F images link this same library. libm only.
add_library(ahrs_physics STATIC src/attitude.cpp src/noise.cpp src/config.cpp src/motion.cpp
                                src/board.cpp)
target_include_directories(ahrs_physics PUBLIC include)
target_link_libraries(ahrs_physics PUBLIC ahrs_core ahrs_hal)
ahrs_portable(ahrs_physics)
find_library(AHRS_LIBM m)
if(AHRS_LIBM)
  target_link_libraries(ahrs_physics PUBLIC ${AHRS_LIBM})
endif()
