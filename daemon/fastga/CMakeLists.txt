# The host's fast, bit-identical GA (vectorised evaluators + feature table on top of ahrs_core).
# Each evaluator is compiled for its own instruction set and chosen at run time, so the binaries
# still run on any x86-64.
add_library(ahrs_fastga STATIC src/fastga.cpp src/evaluator_avx2.cpp src/evaluator_avx512.cpp
  src/engine_avx512.cpp)
target_include_directories(ahrs_fastga PUBLIC include)
target_link_libraries(ahrs_fastga PUBLIC ahrs_core)
# As in the core: the square root is the instruction, with no errno branch; no result changes.
target_compile_options(ahrs_fastga PRIVATE -fno-math-errno)
set_source_files_properties(src/evaluator_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(src/evaluator_avx512.cpp src/engine_avx512.cpp
  PROPERTIES COMPILE_OPTIONS "-mavx512f")

# A board's dataset read back (download.hpp) and its run replayed on the host (replay.hpp): the
# GA above with the board's own settings mapping, refinement and vertical fit (firmware/app and
# core), for ahrsd, the benches and tests.
add_library(ahrs_replay STATIC src/replay.cpp src/download.cpp)
target_link_libraries(ahrs_replay PUBLIC ahrs_fastga ahrs_app ahrs_core ahrs_protocol)
