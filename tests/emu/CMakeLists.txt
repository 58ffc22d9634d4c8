# The emulator: its sensor physics and hardware layer (unit tests) and ahrs-emu end to end over
# the pty.
ahrs_test(emu_physics_test SOURCES physics_test.cpp turntable_test.cpp LIBS ahrs_physics)
ahrs_test(emu_hal_test SOURCES hal_test.cpp LIBS ahrs_emu_hal)

# UBSan's vptr check needs the typeinfo of every polymorphic class it meets, and the portable
# libraries (physics, app) are built without RTTI, so host code using their classes skips it.
if(AHRS_SANITIZE)
  target_compile_options(emu_physics_test PRIVATE -fno-sanitize=vptr)
endif()

# End to end: ahrs-emu started as a child process on a temporary --link path.
find_package(nlohmann_json REQUIRED)
ahrs_test(emu_e2e_test SOURCES e2e_test.cpp e2e_support.cpp emu_client.cpp
          LIBS ahrs_protocol ahrs_app ahrs_core ahrs_replay nlohmann_json::nlohmann_json)
add_dependencies(emu_e2e_test ahrs-emu)
# Coverage gate, accelerometer term and reduced model end to end.
ahrs_test(emu_coverage_e2e_test SOURCES coverage_e2e_test.cpp e2e_support.cpp emu_client.cpp
          LIBS ahrs_protocol ahrs_app ahrs_core ahrs_replay nlohmann_json::nlohmann_json)
add_dependencies(emu_coverage_e2e_test ahrs-emu)
# The board and the programs against the documents: info example, progress interval, live
# coverage, --version.
ahrs_test(emu_document_test SOURCES board_document_test.cpp e2e_support.cpp emu_client.cpp
          LIBS ahrs_protocol ahrs_app ahrs_core ahrs_replay nlohmann_json::nlohmann_json)
add_dependencies(emu_document_test ahrs-emu)
