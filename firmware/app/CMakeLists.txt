# The board's firmware application: sampling, streams, on-device calibration, heading, NV store
# and the protocol's command set, behind the hardware interfaces of firmware/hal. Portable: the
# emulator (ports/emu) and the Cortex-M4F image (ports/mps2) link this same library.
add_library(ahrs_app STATIC
  src/calibration.cpp
  src/cal_store.cpp
  src/cal_job.cpp
  src/coverage.cpp
  src/sampler.cpp
  src/heading.cpp
  src/quality.cpp
  src/run_settings.cpp
  src/tx_queue.cpp
  src/app.cpp
  src/commands.cpp
  src/calibrate.cpp)
target_include_directories(ahrs_app PUBLIC include)
target_link_libraries(ahrs_app PUBLIC ahrs_core ahrs_protocol ahrs_hal)
ahrs_portable(ahrs_app)
# sqrtf/atan2f without errno (changes no result; never -ffast-math).
target_compile_options(ahrs_app PRIVATE -fno-math-errno)
