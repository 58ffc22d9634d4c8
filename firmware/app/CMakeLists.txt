# The board's firmware application: sampling, streams, on-device calibration, heading, NV store
# and the protocol's command set, behind the hardware interfaces of hal.hpp. Portable: the
# emulator (ports/emu) and the Cortex-M4F image (ports/mps2) link this same library.
add_library(ahrs_app STATIC
  src/calibration.cpp
  src/cal_store.cpp
  src/cal_job.cpp
  src/sampler.cpp
  src/heading.cpp)
target_include_directories(ahrs_app PUBLIC include)
target_link_libraries(ahrs_app PUBLIC ahrs_core)
if(TARGET ahrs_protocol)
  target_link_libraries(ahrs_app PUBLIC ahrs_protocol)
endif()
ahrs_portable(ahrs_app)
target_compile_options(ahrs_app PRIVATE -fno-math-errno)
