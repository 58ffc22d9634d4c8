// The board's non-volatile memory: a host file of kNvBytes reached through semihosting, so a
// stored calibration survives a restart of QEMU as it would a power cycle. scripts/run-qemu
// creates the file (erased: all 0xFF) and checks its size before it boots the image; the same
// file format as ahrs-emu's --nv, so one file works with both. Every read and write goes straight
// to the file (no RAM copy): a write the host completed is on the disk even if QEMU is killed
// the next instant.
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"

namespace ahrs::port {

inline constexpr uint32_t kNvBytes = 4096;

class SemihostNv final : public ahrs::app::NvStorage {
 public:
  enum class OpenResult : uint8_t { ok, cannot_open, wrong_size };

  // Opens path for reading and writing. On failure the storage stays unavailable: size() is 0,
  // so the App reports every store as a storage failure.
  [[nodiscard]] OpenResult open(const char* path);

  uint32_t size() const override { return handle_ >= 0 ? kNvBytes : 0; }
  [[nodiscard]] bool read(uint32_t offset, uint8_t* buf, uint32_t n) override;
  [[nodiscard]] bool write(uint32_t offset, const uint8_t* buf, uint32_t n) override;

 private:
  bool in_range(uint32_t offset, uint32_t n) const {
    return handle_ >= 0 && offset <= kNvBytes && n <= kNvBytes - offset;
  }

  int handle_ = -1;
};

}  // namespace ahrs::port
