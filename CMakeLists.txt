cmake_minimum_required(VERSION 3.25)
project(ahrsbench VERSION 0.1.0 LANGUAGES C CXX)

# One tree, two kinds of build:
#  - host (default): protocol, firmware core + emulator, daemon, tools, tests, benchmarks;
#  - cross (CMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake): only what runs on the board.
# The host build drives the cross build as a sub-build (see firmware/CMakeLists.txt).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(AHRS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AHRS_CROSS_FIRMWARE "From a host build, also build the board firmware with arm-none-eabi" ON)

include(cmake/AhrsFlags.cmake)
include(GNUInstallDirs)

add_subdirectory(protocol)
add_subdirectory(firmware)
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(daemon)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(bench)
  include(cmake/AhrsInstall.cmake)  # cmake --install: programs, firmware, docs, man, systemd, udev
  include(cmake/AhrsPackage.cmake)  # cpack -G DEB
endif()
