# The emulator: its sensor physics and hardware layer (unit tests) and ahrs-emu end to end over
# the pty.
ahrs_test(emu_physics_test SOURCES physics_test.cpp turntable_test.cpp LIBS ahrs_physics)
ahrs_test(emu_hal_test SOURCES hal_test.cpp LIBS ahrs_emu_hal)

# UBSan's vptr check needs the typeinfo of every polymorphic class it meets, and the portable
# libraries (physics, app) are built without RTTI, so host code using their classes skips it.
if(AHRS_SANITIZE)
  target_compile_options(emu_physics_test PRIVATE -fno-sanitize=vptr)
endif()

# End to end: ahrs-emu started as a child process on a temporary --link path, driven through the
# daemon's board link (emu_client), one library for the three tests below.
find_package(nlohmann_json REQUIRED)
add_library(ahrs_emu_e2e STATIC e2e_support.cpp emu_client.cpp)
target_link_libraries(ahrs_emu_e2e PUBLIC ahrs_link ahrs_protocol ahrs_app ahrs_core ahrs_replay
                                          ahrs_test_tempdir nlohmann_json::nlohmann_json
                                          GTest::gtest)
target_compile_definitions(ahrs_emu_e2e PRIVATE AHRS_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(ahrs_emu_e2e ahrs-emu)
ahrs_test(emu_e2e_test SOURCES e2e_test.cpp LIBS ahrs_emu_e2e)
# Coverage gate, accelerometer term and reduced model end to end.
ahrs_test(emu_coverage_e2e_test SOURCES coverage_e2e_test.cpp LIBS ahrs_emu_e2e)
# The board and the programs against the documents: info example, progress interval, live
# coverage, --version.
ahrs_test(emu_document_test SOURCES board_document_test.cpp LIBS ahrs_emu_e2e)
