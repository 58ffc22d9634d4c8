// The board's non-volatile memory in the emulator: a fixed-size file (--nv FILE), or memory
// when no file is given (a board whose flash is blank at every start).
//
// The file is created erased (all 0xFF) when missing, through a temporary file and rename so
// that a half-created file never exists; an existing file of another size is refused. Every
// write goes straight to the file (pwrite, then fdatasync), so killing the emulator at any
// moment keeps what was written, as flash would.
//
// Power-loss fault (--fault power-loss-store=N): the N-th calibration store (a write that is
// not an erase, i.e. not all 0xFF or all 0x00) writes only its first half, then calls the
// power-loss handler, which ends the process as a power cut would.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ahrs/hal/hal.hpp"

namespace ahrs::emu {

inline constexpr uint32_t kNvSize = 4096;

class NvStore final : public ahrs::app::NvStorage {
 public:
  // path empty: in memory. Throws std::runtime_error "NV file PATH: reason".
  explicit NvStore(const std::string& path, uint32_t size = kNvSize);
  ~NvStore();
  NvStore(const NvStore&) = delete;
  NvStore& operator=(const NvStore&) = delete;

  uint32_t size() const override { return size_; }
  [[nodiscard]] bool read(uint32_t offset, uint8_t* buf, uint32_t n) override;
  [[nodiscard]] bool write(uint32_t offset, const uint8_t* buf, uint32_t n) override;

  // store_number >= 1; the handler must not return (it ends the process). Given
  // (store number, bytes written, bytes asked).
  void cut_power_at_store(uint32_t store_number,
                          std::function<void(uint32_t, uint32_t, uint32_t)> handler);

  uint32_t stores() const { return stores_; }

 private:
  bool put(uint32_t offset, const uint8_t* buf, uint32_t n);

  std::string path_;
  uint32_t size_;
  int fd_ = -1;
  std::vector<uint8_t> memory_;  // used when path_ is empty
  uint32_t stores_ = 0;
  uint32_t cut_at_ = 0;
  std::function<void(uint32_t, uint32_t, uint32_t)> on_power_loss_;
};

}  // namespace ahrs::emu
