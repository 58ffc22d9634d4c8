# The Cortex-M4F image for QEMU's mps2-an386 board (cross build only; see firmware/CMakeLists.txt).
# Run it with scripts/run-qemu; tests/qemu and bench/onboard drive it over its serial port.
# Output: firmware.elf and firmware.map; the link prints the use of the flash and RAM budget
# (mps2.ld: 256 KB / 96 KB, the link fails beyond it), then arm-none-eabi-size, then a check that
# no heap was linked in.
if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

set(ld_script ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
set(common ${CMAKE_CURRENT_SOURCE_DIR}/../common)
add_executable(firmware.elf startup.cpp main.cpp uart.cpp clock.cpp ${common}/startup.cpp
               ${common}/semihost.cpp ${common}/console.cpp ${common}/nv_semihost.cpp
               ${common}/stack.cpp)
target_include_directories(firmware.elf PRIVATE ${common})
set_target_properties(firmware.elf PROPERTIES SUFFIX "" LINK_DEPENDS ${ld_script})
target_link_libraries(firmware.elf PRIVATE ahrs_port_common ahrs_app ahrs_physics ahrs_core
                                           ahrs_protocol m)
ahrs_portable(firmware.elf)
target_compile_options(firmware.elf PRIVATE -fno-math-errno)
target_link_options(firmware.elf PRIVATE -T${ld_script} -nostartfiles
                    -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/firmware.map -Wl,--print-memory-usage)
add_custom_command(TARGET firmware.elf POST_BUILD
  COMMAND arm-none-eabi-size $<TARGET_FILE:firmware.elf>
  COMMAND ${CMAKE_COMMAND} -DNM=arm-none-eabi-nm -DELF=$<TARGET_FILE:firmware.elf>
          -P ${common}/check_no_heap.cmake
  COMMENT "firmware.elf: flash = text + data, RAM = data + bss (stack included)")
# The budget line at every build, not only when the image relinks.
add_custom_target(firmware-budget ALL
  COMMAND ${CMAKE_COMMAND} -DSIZE=arm-none-eabi-size -DELF=$<TARGET_FILE:firmware.elf>
          -DFLASH_BYTES=262144 -DRAM_BYTES=98304 -P ${common}/print_budget.cmake
  DEPENDS firmware.elf)
# The sizes of the core's dataset and GA state on the board, which README.md quotes, at every
# build: read from a probe object that is never linked (ram_sizes.cpp).
add_library(ram_sizes OBJECT ram_sizes.cpp)
target_link_libraries(ram_sizes PRIVATE ahrs_core)
ahrs_portable(ram_sizes)
add_custom_target(ram-sizes ALL
  COMMAND ${CMAKE_COMMAND} -DNM=arm-none-eabi-nm "-DOBJ=$<TARGET_OBJECTS:ram_sizes>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/print_ram_sizes.cmake
  DEPENDS ram_sizes)
