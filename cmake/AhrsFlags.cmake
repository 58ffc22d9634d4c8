# ccache, when scripts/setup has installed it: a clean clone (CI, a second worktree) then
# recompiles only what changed. The base directory and no hashing of the build folder let clones
# in other folders share the cache.
find_program(AHRS_CCACHE ccache)
if(AHRS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # ahrsd compiles with a precompiled header: ccache caches those only with this sloppiness.
  set(launcher env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${AHRS_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${launcher})
endif()

# Flags every target in the project gets.
# -ffp-contract=off: no silent fused multiply-add, so host and board round every float operation
# the same way (the GA must give bit-identical results on both). Never -ffast-math.
add_compile_options(-Wall -Wextra -Werror -ffp-contract=off -fno-fast-math)
# GCC 12 at -O3 (Release) reports restrict and maybe-uninitialized inside libstdc++'s std::string
# and std::variant for plain assignments, copies and concatenations (GCC bug 105651 and its
# kin); in a Release build those two stay warnings, so that it compiles. Every other build type,
# the developers' and CI's included, keeps them errors.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options($<$<CONFIG:Release>:-Wno-error=restrict>
                      $<$<CONFIG:Release>:-Wno-error=maybe-uninitialized>)
endif()
# x86-64 does float math in SSE registers (no x87 excess precision), as the Cortex-M4F FPU does
# in its single-precision registers. The GA's formula uses explicit fused multiply-adds
# (fitness.hpp): -mfma makes them the FMA3 instruction instead of a libm call, as VFMA.F32 is on
# the board. Host programs therefore need an x86-64 CPU with FMA3 (2013 or later).
if(NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-mfma)
endif()

if(AHRS_SANITIZE)
  # vptr checks need RTTI, which the portable code (hardware interfaces with virtual functions)
  # is built without; every other UBSan check stays on.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

# The fuzz configuration (scripts/fuzz): clang's coverage instrumentation on every target, so
# the libFuzzer harnesses of tests/fuzz see inside the libraries. Warnings stay on but do not
# fail this build (clang's set differs from GCC's, which the normal build is held to).
if(AHRS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link -Wno-error -Wno-unknown-warning-option)
endif()

# Portable code that must also build for the board: no exceptions, no RTTI, no heap.
# Applied per target with ahrs_portable(target).
function(ahrs_portable target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()
