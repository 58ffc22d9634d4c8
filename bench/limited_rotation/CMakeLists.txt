# Heading error of every method on a vehicle that cannot tumble (bench/README.md).
# Run: build/bench/limited_rotation/limited_rotation [--seeds 10] [--lambda 64] (about 10 s);
# --quick is the CTest case below.
find_package(CLI11 REQUIRED)
add_executable(limited_rotation main.cpp options.cpp scenario.cpp)
target_link_libraries(limited_rotation PRIVATE ahrs_core ahrs_app ahrs_fastga ahrs_sim
                      ahrs_hostcal ahrs_estimators CLI11::CLI11)
# The quick run (1 seed) must meet bench/README's targets for the rows that have one: the
# noise-corrected lm fits at ±30° (≤ 0.5°) and the reduced model on yaw-only data (≤ 1°). A
# method that fails, a missing row or a crash fails the test through the exit code.
add_test(NAME limited_rotation_quick
         COMMAND limited_rotation --quick --max-rms 30/lm+accel+nw=0.5 --max-rms 30/lm+accel+nc=0.5
                 --max-rms yaw/lm-reduced=1 --max-rms yaw/ga-reduced=1)
set_tests_properties(limited_rotation_quick PROPERTIES TIMEOUT 120)
# The board's vertical fit after the reduced model (core::fit_vertical, its joint stage fitting
# every gene but k22 on the magnitude and the dip) succeeds on every one of the 10 yaw-only seeds
# (a fit that ends without converging fails its seed), after the paper's GA and after the default
# on-device method alike, within the host's joint fit's 0.13° level RMS (est::fit_yaw_joint; all
# three 0.125°, the ±3° tilt figures, 0.196°, printed beside). Under a second.
add_test(NAME limited_rotation_yaw_vertical
         COMMAND limited_rotation --envelopes yaw --seeds 10
                 --methods ga-reduced+vert,ga+lm-reduced+vert,lm-joint+vert
                 --max-rms yaw/ga-reduced+vert=0.15 --max-rms yaw/ga+lm-reduced+vert=0.15
                 --max-rms yaw/lm-joint+vert=0.15)
set_tests_properties(limited_rotation_yaw_vertical PROPERTIES TIMEOUT 60)
# The bound is enforced: an impossible one exits 1 naming the row, and so does a misspelt row.
add_test(NAME limited_rotation_bound_enforced
         COMMAND sh -c "out=$($0 --envelopes yaw --seeds 1 --methods lm-reduced --max-rms yaw/lm-reduced=0.001 --max-rms yaw/lm-redcued=1 2>&1); rc=$?; echo \"$out\"; test $rc -eq 1 && echo \"$out\" | grep -q 'yaw/lm-reduced=0.001: heading RMS' && echo \"$out\" | grep -q 'yaw/lm-redcued=1: no such row'"
                 $<TARGET_FILE:limited_rotation>)
set_tests_properties(limited_rotation_bound_enforced PROPERTIES TIMEOUT 60)
