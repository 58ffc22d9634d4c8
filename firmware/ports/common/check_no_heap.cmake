# Fails the build when the image contains the heap: run as
#   cmake -DNM=arm-none-eabi-nm -DELF=firmware.elf -P check_no_heap.cmake
# The firmware has fixed buffers only; a malloc pulled in by some library call (newlib's stdio,
# a C++ runtime helper) would show here as a defined symbol.
execute_process(COMMAND ${NM} --defined-only ${ELF} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "check_no_heap: ${NM} failed on ${ELF}")
endif()
foreach(name malloc _malloc_r free _free_r _sbrk _sbrk_r realloc calloc)
  if(symbols MATCHES "[ \t][TtWw] ${name}\n")
    message(FATAL_ERROR "check_no_heap: ${ELF} defines ${name}: something pulls in the heap "
                        "(see firmware.map for the caller)")
  endif()
endforeach()
