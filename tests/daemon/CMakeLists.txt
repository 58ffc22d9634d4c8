# ahrsd and ahrsctl end to end: the real binaries (their paths by generator expressions) on
# ahrs-emu boards over temporary ptys.
find_package(nlohmann_json REQUIRED)
ahrs_test(ahrsd_e2e_test SOURCES e2e_test.cpp harness.cpp
          LIBS ahrs_hostcal nlohmann_json::nlohmann_json)
target_compile_definitions(ahrsd_e2e_test PRIVATE
  AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
  AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
add_dependencies(ahrsd_e2e_test ahrs-emu ahrsd ahrsctl)
# ahrsctl swing on the emulator's turntable and NMEA compass.
ahrs_test(swing_e2e_test SOURCES swing_e2e_test.cpp harness.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(swing_e2e_test PRIVATE
  AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
  AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
add_dependencies(swing_e2e_test ahrs-emu ahrsd ahrsctl)
# Quality gates, accelerometer term and reduced model through ahrsd and ahrsctl.
ahrs_test(gates_e2e_test SOURCES gates_e2e_test.cpp harness.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(gates_e2e_test PRIVATE
  AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
  AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
add_dependencies(gates_e2e_test ahrs-emu ahrsd ahrsctl)
# Only verified runs are stored, cancels, final statuses, exit codes and JSON errors.
ahrs_test(trust_e2e_test SOURCES trust_e2e_test.cpp harness.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(trust_e2e_test PRIVATE
  AHRS_EMU_BIN="$<TARGET_FILE:ahrs-emu>" AHRSD_BIN="$<TARGET_FILE:ahrsd>"
  AHRSCTL_BIN="$<TARGET_FILE:ahrsctl>")
add_dependencies(trust_e2e_test ahrs-emu ahrsd ahrsctl)

# The daemon's parts without processes (replay, records, JSON).
ahrs_test(ahrsd_unit_test SOURCES units_test.cpp LIBS ahrsd_core ahrs_sim)

# A host fit through ahrsd's upload message into the firmware application (tests/firmware's
# in-memory board): what the board applies is what the host computed.
ahrs_test(ahrsd_host_upload_test SOURCES host_upload_test.cpp LIBS ahrsd_core ahrs_sim ahrs_app)
target_include_directories(ahrsd_host_upload_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)

# How ahrsctl and ahrs-station find the daemon's socket when none is given.
ahrs_test(ahrsctl_find_socket_test SOURCES find_socket_test.cpp LIBS ahrsctl_client)
