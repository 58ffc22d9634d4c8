# ahrs-emu: the firmware application on the host, behind the simulated hardware (host code: it
# may use the STL, exceptions and POSIX; the firmware and physics it runs stay portable).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

# The hardware layer, as a library so tests/emu can test its parts without a pty client.
add_library(ahrs_emu_hal STATIC faults.cpp pty.cpp link_uart.cpp nv_file.cpp speed_clock.cpp
                                truth_file.cpp options.cpp nmea_out.cpp
                                distortion_file.cpp)
target_include_directories(ahrs_emu_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ahrs_emu_hal PUBLIC ahrs_physics ahrs_core ahrs_app
                                          nlohmann_json::nlohmann_json CLI11::CLI11
                                   PRIVATE Eigen3::Eigen ahrs_wmm)
# UBSan's vptr check needs typeinfo, which the portable (no-RTTI) classes do not have.
if(AHRS_SANITIZE)
  target_compile_options(ahrs_emu_hal PUBLIC -fno-sanitize=vptr)
endif()

# The board's App (firmware/app) on the emulator's HAL.
add_executable(ahrs-emu main.cpp)
target_link_libraries(ahrs-emu PRIVATE ahrs_emu_hal ahrs_app)
install(TARGETS ahrs-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
