# The emulator: its sensor physics and hardware layer (unit tests) and ahrs-emu end to end over
# the pty.
ahrs_test(emu_physics_test SOURCES physics_test.cpp turntable_test.cpp LIBS ahrs_physics)
ahrs_test(emu_hal_test SOURCES hal_test.cpp LIBS ahrs_emu_hal)

# UBSan's vptr check needs the typeinfo of every polymorphic class it meets, and the portable
# libraries (physics, app) are built without RTTI, so host code using their classes skips it.
if(AHRS_SANITIZE)
  target_compile_options(emu_physics_test PRIVATE -fno-sanitize=vptr)
endif()
