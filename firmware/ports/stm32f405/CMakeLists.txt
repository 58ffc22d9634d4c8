# The STM32F405 images (cross build only; see firmware/CMakeLists.txt):
#  - firmware-qemu.elf: for QEMU's netduinoplus2 (scripts/run-qemu --machine netduinoplus2), with
#    the simulated sensors and NV through semihosting, as on mps2;
#  - firmware.elf: for a board (scripts/flash), NV in flash sectors 10-11, no semihosting;
# each also as .bin and .hex, with firmware-*.map. The link prints the use of the flash and RAM
# (stm32f405.ld: 768 KB of the 1 MB flash, the rest being the NV sectors; 128 KB of the 192 KB
# RAM, the CCM unused), then a check that no heap was linked in.
if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

set(common ${CMAKE_CURRENT_SOURCE_DIR}/../common)
set(ld_script ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
set(AHRS_STM32_HSE_HZ 8000000 CACHE STRING "STM32F405 board: HSE crystal frequency in Hz")

# The port's drivers, shared by both images.
add_library(stm32_port STATIC startup.cpp clock_tree.cpp systick_clock.cpp usart.cpp flash_nv.cpp
            ${common}/startup.cpp ${common}/console.cpp ${common}/stack.cpp)
target_include_directories(stm32_port PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${common})
target_compile_definitions(stm32_port PUBLIC AHRS_STM32_HSE_HZ=${AHRS_STM32_HSE_HZ})
target_link_libraries(stm32_port PUBLIC ahrs_app)
ahrs_portable(stm32_port)

function(stm32_image name)
  # Targets stm32-NAME (mps2 has a firmware.elf target already); the file is NAME.elf.
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBS")
  set(elf stm32-${name})
  add_executable(${elf} ${arg_SOURCES})
  set_target_properties(${elf} PROPERTIES OUTPUT_NAME ${name}.elf SUFFIX ""
                        LINK_DEPENDS ${ld_script})
  # The whole archive of the port: its vector table and handlers are reached from no code.
  target_link_libraries(${elf} PRIVATE -Wl,--whole-archive stm32_port -Wl,--no-whole-archive
                        ${arg_LIBS} ahrs_app ahrs_core ahrs_protocol m)
  ahrs_portable(${elf})
  target_compile_options(${elf} PRIVATE -fno-math-errno)
  target_link_options(${elf} PRIVATE -T${ld_script} -nostartfiles
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map -Wl,--print-memory-usage)
  add_custom_command(TARGET ${elf} POST_BUILD
    COMMAND arm-none-eabi-objcopy -O binary $<TARGET_FILE:${elf}> ${CMAKE_CURRENT_BINARY_DIR}/${name}.bin
    COMMAND arm-none-eabi-objcopy -O ihex $<TARGET_FILE:${elf}> ${CMAKE_CURRENT_BINARY_DIR}/${name}.hex
    COMMAND ${CMAKE_COMMAND} -DNM=arm-none-eabi-nm -DELF=$<TARGET_FILE:${elf}>
            -P ${common}/check_no_heap.cmake
    COMMENT "${name}.elf: .bin, .hex, no-heap check")
  add_custom_target(${elf}-budget ALL
    COMMAND ${CMAKE_COMMAND} -DSIZE=arm-none-eabi-size -DELF=$<TARGET_FILE:${elf}>
            -DNAME=stm32f405/${name}.elf -DFLASH_BYTES=1048576 -DRAM_BYTES=196608
            "-DRAM_NOTE=: the image uses the 131072 bytes of SRAM only, not the CCM" -P ${common}/print_budget.cmake
    DEPENDS ${elf})
endfunction()

stm32_image(firmware-qemu SOURCES main_qemu.cpp hooks_semihost.cpp ${common}/semihost.cpp
            ${common}/nv_semihost.cpp LIBS ahrs_physics ahrs_port_common)
stm32_image(firmware SOURCES main_board.cpp hooks_board.cpp board_bus.cpp board_sensors.cpp
            lis3mdl.cpp mpu6000.cpp)
