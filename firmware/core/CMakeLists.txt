# The calibration core: the GA, its fitness, normalisation and PRNG, coverage and quality
# gates. Portable: the board, the emulator, magcal and the daemon all link this very library.
add_library(ahrs_core STATIC src/status.cpp src/normalise.cpp src/fitness.cpp src/ga.cpp
                             src/quality.cpp src/refine.cpp
                             src/refine_sums.cpp src/vertical.cpp)
target_include_directories(ahrs_core PUBLIC include)
ahrs_portable(ahrs_core)
# sqrtf becomes the square-root instruction (sqrtss / vsqrt.f32) without an errno branch; this
# changes no result, unlike -ffast-math, which is never used.
target_compile_options(ahrs_core PRIVATE -fno-math-errno)
# In the fuzz configuration, edge coverage but no comparison tracing here: the core's
# comparisons are loop bounds over the dataset, the GA's population and the 9x9 sums, which the
# fuzzer's bytes do not reach (they reach the board as commands, its samples come from the fake
# sensor), and tracing them took 40 % of the board harness's time (perf, bench/README).
if(AHRS_FUZZ)
  target_compile_options(ahrs_core PRIVATE -fno-sanitize-coverage=trace-cmp)
endif()
