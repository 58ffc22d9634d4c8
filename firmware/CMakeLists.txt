# The board's code. Everything here is portable (no heap, exceptions or RTTI) unless it sits in
# ports/ for the host emulator.
add_subdirectory(core)
add_subdirectory(hal)
# Host-only: sim (the paper's data generator, for magcal simulate and the tests: it uses libm
# freely and no board runs it) and ports/emu; ports/mps2 and ports/stm32f405 exist only in the
# cross build; ports/common's portable library in both.
set(parts physics app ports/common)
if(CMAKE_CROSSCOMPILING)
  list(APPEND parts ports/mps2 ports/stm32f405)
else()
  list(APPEND parts sim ports/emu)
endif()
foreach(dir ${parts})
  add_subdirectory(${dir})
endforeach()

# From a host build, build the same sources for the Cortex-M4F as a sub-build, so every host
# build (and CI) proves the portable code still compiles for the board, and print its size.
if(NOT CMAKE_CROSSCOMPILING AND AHRS_CROSS_FIRMWARE)
  find_program(AHRS_ARM_GXX arm-none-eabi-g++ REQUIRED)
  include(ExternalProject)
  ExternalProject_Add(firmware-arm
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/arm
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi.cmake
               -DCMAKE_BUILD_TYPE=Release -G Ninja
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    USES_TERMINAL_BUILD ON)
endif()

if(CMAKE_CROSSCOMPILING)
  # Print the size of what the board links, so growth is seen in every build log.
  set(arm_libs ahrs_core)
  foreach(lib ahrs_protocol ahrs_app ahrs_physics)
    list(APPEND arm_libs ${lib})
  endforeach()
  set(arm_files)
  foreach(lib ${arm_libs})
    list(APPEND arm_files $<TARGET_FILE:${lib}>)
  endforeach()
  add_custom_target(arm-size ALL
    COMMAND arm-none-eabi-size -t ${arm_files}
    DEPENDS ${arm_libs}
    COMMENT "Cortex-M4F object sizes (text = flash, data+bss = RAM)")
endif()
