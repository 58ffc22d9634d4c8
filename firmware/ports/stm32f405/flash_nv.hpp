// The calibration store's non-volatile memory in the STM32F405's own flash: two sectors, one per
// slot of the App's CalStore (cal_store.hpp), so that erasing one slot's sector never touches the
// other slot. NvStorage bytes [i·kSlotBytes, (i+1)·kSlotBytes) are the first kSlotBytes of
// sector kNvSectors[i]; the rest of each sector stays erased.
//
// A write merges the new bytes into the region's current words. When that only clears bits (as
// on an erased region, the CalStore's normal case after an erase), the changed words are
// programmed in place; otherwise the sector is erased and every word that is not 0xFFFFFFFF is
// programmed, lowest address first, so the CRC at the end of a slot lands last. Either way only
// the addressed slot's sector changes, so a power cut at any step (inside an erase, between two
// words, inside a word) leaves the other slot as it was, which is what the CalStore's two-slot
// scheme needs. Tested on a host model of the flash interface (tests/stm32f405).
//
// The flash interface [RM0090 3.9]: KEYR unlocks CR with two keys; CR.SER + SNB + STRT erases a
// sector; CR.PG with PSIZE = x32 lets one word be written to the array; SR.BSY is polled (bounded:
// a 128 KB sector takes up to 4 s [datasheet DS8626, table 42]) and its error flags (WRPERR,
// PGAERR, PGPERR, PGSERR, OPERR) checked and cleared after each operation; CR is locked again
// whatever happened. While the flash is busy the core stalls on every fetch from it, so the USART
// may overrun during an erase (counted).
#pragma once
#include <cstdint>

#include "ahrs/app/cal_store.hpp"
#include "ahrs/hal/hal.hpp"

namespace ahrs::stm32 {

// Word access to the flash interface and the flash array: memory-mapped on silicon
// (MmioFlashBus), a model on the host.
class FlashBus {
 public:
  virtual uint32_t read32(uint32_t address) = 0;
  virtual void write32(uint32_t address, uint32_t value) = 0;

 protected:
  ~FlashBus() = default;
};

namespace flash_if {
inline constexpr uint32_t kKeyr = 0x40023C04;
inline constexpr uint32_t kSr = 0x40023C0C;
inline constexpr uint32_t kCr = 0x40023C10;
inline constexpr uint32_t kKey1 = 0x45670123;
inline constexpr uint32_t kKey2 = 0xCDEF89AB;
inline constexpr uint32_t kSrEop = 1u << 0;
inline constexpr uint32_t kSrOperr = 1u << 1;
inline constexpr uint32_t kSrWrperr = 1u << 4;
inline constexpr uint32_t kSrPgaerr = 1u << 5;
inline constexpr uint32_t kSrPgperr = 1u << 6;
inline constexpr uint32_t kSrPgserr = 1u << 7;
inline constexpr uint32_t kSrBsy = 1u << 16;
inline constexpr uint32_t kSrErrors = kSrOperr | kSrWrperr | kSrPgaerr | kSrPgperr | kSrPgserr;
inline constexpr uint32_t kCrPg = 1u << 0;
inline constexpr uint32_t kCrSer = 1u << 1;
inline constexpr uint32_t kCrSnbShift = 3;
inline constexpr uint32_t kCrPsizeX32 = 2u << 8;
inline constexpr uint32_t kCrStrt = 1u << 16;
inline constexpr uint32_t kCrLock = 1u << 31;
}  // namespace flash_if

// Sectors 10 and 11, the last two 128 KB sectors of the 1 MB part (stm32f405.ld keeps the image
// out of them).
inline constexpr uint32_t kNvSectors[2] = {10, 11};
inline constexpr uint32_t kNvSectorBase[2] = {0x080C0000, 0x080E0000};
inline constexpr uint32_t kNvRegionBytes = ahrs::app::kSlotBytes;
// Polls of SR.BSY before an operation counts as failed: comfortably above a 4 s sector erase
// at 168 MHz (a poll is several cycles).
inline constexpr uint32_t kFlashBusyPolls = 200000000;

enum class FlashError : uint8_t { none, locked, busy_timeout, write_protected, programming, verify };

class FlashNv final : public ahrs::app::NvStorage {
 public:
  explicit FlashNv(FlashBus& bus, uint32_t busy_polls = kFlashBusyPolls)
      : bus_(bus), busy_polls_(busy_polls) {}

  uint32_t size() const override { return 2 * kNvRegionBytes; }
  [[nodiscard]] bool read(uint32_t offset, uint8_t* buf, uint32_t n) override;
  [[nodiscard]] bool write(uint32_t offset, const uint8_t* buf, uint32_t n) override;

  // Why the last failed write failed (none after a success).
  FlashError last_error() const { return last_error_; }
  uint32_t erases() const { return erases_; }

 private:
  bool write_region(uint32_t region, uint32_t at, const uint8_t* buf, uint32_t n);
  bool unlock();
  void lock();
  bool wait_idle();
  bool finish(uint32_t address, uint32_t expect, bool check_word);
  bool erase_sector(uint32_t region);
  bool program_word(uint32_t address, uint32_t value);

  FlashBus& bus_;
  uint32_t busy_polls_;
  FlashError last_error_ = FlashError::none;
  uint32_t erases_ = 0;
};

const char* flash_error_text(FlashError e);

}  // namespace ahrs::stm32
