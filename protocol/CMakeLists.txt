# The framed serial protocol library (see PROTOCOL.md). Depends on nothing but libc: the board
# firmware, the emulator and the daemon all link this same library.
add_library(ahrs_protocol STATIC
  src/status.cpp src/crc32c.cpp src/cobs.cpp src/frame.cpp src/session.cpp src/registry.cpp)
target_include_directories(ahrs_protocol PUBLIC include)
ahrs_portable(ahrs_protocol)
