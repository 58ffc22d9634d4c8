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
