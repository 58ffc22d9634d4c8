# ahrsd and ahrsctl end to end: the real binaries (their paths by generator expressions) on
# ahrs-emu boards over temporary ptys.
daemon_e2e_test(ahrsd_e2e_test SOURCES e2e_test.cpp LIBS ahrs_hostcal)
# ahrsctl swing on the emulator's turntable and NMEA compass.
daemon_e2e_test(swing_e2e_test SOURCES swing_e2e_test.cpp)
# Quality gates, accelerometer term, reduced model and --location through ahrsd and ahrsctl.
daemon_e2e_test(gates_e2e_test SOURCES gates_e2e_test.cpp LIBS ahrs_wmm)
# Only verified runs are stored, cancels, final statuses, exit codes and JSON errors.
daemon_e2e_test(trust_e2e_test SOURCES trust_e2e_test.cpp)

# The daemon's parts without processes (replay, records, JSON).
ahrs_test(ahrsd_unit_test SOURCES units_test.cpp LIBS ahrsd_core ahrs_sim)

# A host fit through ahrsd's upload message into the firmware application (tests/firmware's
# in-memory board): what the board applies is what the host computed.
ahrs_test(ahrsd_host_upload_test SOURCES host_upload_test.cpp LIBS ahrsd_core ahrs_sim ahrs_app)
target_include_directories(ahrsd_host_upload_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware)

# How ahrsctl and ahrs-station find the daemon's socket when none is given.
ahrs_test(ahrsctl_find_socket_test SOURCES find_socket_test.cpp LIBS ahrsctl_client)
# The daemon's error codes and ahrsctl's exit codes against CONTROL.md.
ahrs_test(ahrs_error_codes_test SOURCES error_codes_test.cpp LIBS ahrsctl_client)
