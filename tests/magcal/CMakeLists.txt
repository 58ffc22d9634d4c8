# magcal end to end through the real binary (bad input, raw units, the real recordings), and its
# method dispatcher directly.
ahrs_test(magcal_test
  SOURCES cli_errors_test.cpp cli_fit_test.cpp real_data_test.cpp dispatch_test.cpp
          accel_model_test.cpp lm_noise_test.cpp noise_gate_test.cpp
  LIBS ahrs_magcal ahrs_hostcal ahrs_core)
target_compile_definitions(magcal_test PRIVATE MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(magcal_test magcal)

# What the product writes (ahrsd's dataset.csv, ahrsctl stream --out, magcal simulate), read back
# by magcal fit, through the real binaries on an ahrs-emu board (tests/daemon's harness).
daemon_e2e_test(magcal_roundtrip_test SOURCES writers_roundtrip_test.cpp)
target_compile_definitions(magcal_roundtrip_test PRIVATE MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(magcal_roundtrip_test magcal)

# magcal fit --location: the World Magnetic Model's declination and plausibility gate.
find_package(nlohmann_json REQUIRED)
ahrs_test(magcal_location_test SOURCES location_test.cpp LIBS ahrs_wmm nlohmann_json::nlohmann_json)
target_compile_definitions(magcal_location_test PRIVATE MAGCAL_BIN="$<TARGET_FILE:magcal>")
add_dependencies(magcal_location_test magcal)
