// The image's boot arguments: the semihosting command line that scripts/run-qemu gives QEMU
// (-semihosting-config arg=...), i.e. the program name followed by key=value words:
//   nv=PATH      host file of the non-volatile memory (none: no storage; stores fail)
//   seed=N       seed of the simulated sensor's noise (default 1), as ahrs-emu --seed
//   preset=NAME  sensor and distortion preset: clean, paper, rouv (default rouv)
//   serial=TEXT  board serial number, 1..24 printable ASCII characters (default MPS2-0001)
//   envelope=DEG pitch/roll envelope of the simulated manoeuvre, whole degrees 1..180 (default
//                180, the full sphere), as ahrs-emu --envelope: 3 is a vehicle that only yaws
//   boot=N       boot id, non-zero 32-bit (default 0: the App derives one; under -icount the
//                board is deterministic, so run-qemu passes a random one at each start)
// Portable (no semihosting here), so tests/qemu checks the parser on the host.
#pragma once
#include <cstdint>

namespace ahrs::port {

inline constexpr uint32_t kBootPathMax = 255;
inline constexpr uint32_t kBootSerialMax = 24;
inline constexpr uint32_t kBootPresetMax = 11;

struct BootArgs {
  char nv[kBootPathMax + 1] = {};
  uint64_t seed = 1;
  char preset[kBootPresetMax + 1] = "rouv";
  char serial[kBootSerialMax + 1] = "MPS2-0001";
  uint32_t boot_id = 0;
  uint32_t envelope_deg = 180;
};

// Parses a NUL-terminated command line into out. On failure returns false with a one-line
// message in error (e.g. "boot argument 'seed=x': not a decimal number") and out unspecified.
[[nodiscard]] bool parse_boot_args(const char* line, BootArgs& out, char* error,
                                   uint32_t error_cap);

}  // namespace ahrs::port
