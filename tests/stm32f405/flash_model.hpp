// A host model of the STM32F405's flash interface and of the two flash sectors the NV store uses,
// as RM0090 (3.5-3.9) describes them:
//  - an erased word reads 0xFFFFFFFF; programming a word can only clear bits (the array keeps
//    old & new); only a sector erase sets bits again;
//  - FLASH_CR is locked after reset; KEY1 then KEY2 in FLASH_KEYR unlocks it, any other sequence
//    locks it until the next reset; CR.LOCK written 1 locks it again; CR writes while locked are
//    ignored;
//  - a write to the array needs CR.PG (else PGSERR), PSIZE = x32 for a word (else PGPERR) and an
//    aligned address (else PGAERR); a protected sector gives WRPERR; an erase starts with
//    CR.SER + SNB + STRT; SR.BSY reads set for a few polls after each operation; SR's error bits
//    are cleared by writing 1;
//  - a power cut at the n-th operation (erase or word program): an erase leaves the sector with a
//    prefix erased and one word garbled, a program leaves a partial word (some of its bits
//    cleared); the model then throws PowerCut, and power_on() resets the registers but keeps
//    the array, as a real reset does.
#pragma once
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "flash_nv.hpp"

namespace stm32_test {

namespace fi = ahrs::stm32::flash_if;

struct PowerCut {};

class FlashModel final : public ahrs::stm32::FlashBus {
 public:
  static constexpr uint32_t kSectorBytes = 128 * 1024;

  FlashModel() {
    for (auto& s : sectors_) s.assign(kSectorBytes / 4, 0xFFFFFFFFu);
  }

  // Configuration of the model.
  void cut_at(uint64_t op) { cut_at_ = op; }   // 0: never
  void protect(uint32_t slot) { protected_[slot] = true; }
  void stuck_busy(bool on) { stuck_busy_ = on; }
  void keys_rejected(bool on) { keys_rejected_ = on; }

  // A reset: registers as after power-on, the array unchanged.
  void power_on() {
    cr_ = fi::kCrLock;
    sr_ = 0;
    key_stage_ = 0;
    lockout_ = false;
    busy_reads_ = 0;
    cut_at_ = 0;
  }

  uint64_t operations() const { return ops_; }
  bool locked() const { return (cr_ & fi::kCrLock) != 0; }
  uint32_t word(uint32_t slot, uint32_t index) const { return sectors_[slot][index]; }
  void set_word(uint32_t slot, uint32_t index, uint32_t v) { sectors_[slot][index] = v; }

  uint32_t read32(uint32_t address) override {
    if (address == fi::kSr) {
      uint32_t sr = sr_;
      if (stuck_busy_ || busy_reads_ > 0) sr |= fi::kSrBsy;
      if (busy_reads_ > 0) --busy_reads_;
      return sr;
    }
    if (address == fi::kCr) return cr_;
    uint32_t slot, index;
    if (!in_array(address, slot, index)) throw std::logic_error("read of an unmodelled address");
    return sectors_[slot][index];
  }

  void write32(uint32_t address, uint32_t value) override {
    if (address == fi::kKeyr) return write_key(value);
    if (address == fi::kSr) {
      sr_ &= ~(value & (fi::kSrErrors | fi::kSrEop));
      return;
    }
    if (address == fi::kCr) return write_cr(value);
    uint32_t slot, index;
    if (!in_array(address & ~3u, slot, index)) throw std::logic_error("write to an unmodelled address");
    if (locked() || (cr_ & fi::kCrPg) == 0 || busy()) return error(fi::kSrPgserr);
    if ((cr_ & (3u << 8)) != fi::kCrPsizeX32) return error(fi::kSrPgperr);
    if ((address & 3u) != 0) return error(fi::kSrPgaerr);
    if (protected_[slot]) return error(fi::kSrWrperr);
    const uint32_t old = sectors_[slot][index];
    if (cut_now()) {
      // Part of the bits that should go to 0 did.
      sectors_[slot][index] = old & (value | static_cast<uint32_t>(rng_()));
      throw PowerCut{};
    }
    sectors_[slot][index] = old & value;
    finish_op();
  }

 private:
  static bool in_array(uint32_t address, uint32_t& slot, uint32_t& index) {
    for (uint32_t s = 0; s < 2; ++s) {
      const uint32_t base = ahrs::stm32::kNvSectorBase[s];
      if (address >= base && address < base + kSectorBytes) {
        slot = s;
        index = (address - base) / 4;
        return true;
      }
    }
    return false;
  }

  bool busy() const { return stuck_busy_ || busy_reads_ > 0; }
  void error(uint32_t flag) { sr_ |= flag; }
  bool cut_now() { return ++ops_ == cut_at_; }
  void finish_op() {
    busy_reads_ = 3;
    sr_ |= fi::kSrEop;
  }

  void write_key(uint32_t value) {
    if (!locked()) return;
    if (lockout_ || keys_rejected_) {
      lockout_ = true;
      return;
    }
    if (key_stage_ == 0 && value == fi::kKey1) {
      key_stage_ = 1;
    } else if (key_stage_ == 1 && value == fi::kKey2) {
      key_stage_ = 0;
      cr_ &= ~fi::kCrLock;
    } else {
      lockout_ = true;  // a wrong sequence: locked until the next reset
    }
  }

  void write_cr(uint32_t value) {
    if (locked()) return;
    cr_ = value & (fi::kCrPg | fi::kCrSer | (0xFu << fi::kCrSnbShift) | (3u << 8) | fi::kCrLock);
    if ((value & fi::kCrStrt) == 0 || (value & fi::kCrSer) == 0) return;
    if (busy()) return error(fi::kSrPgserr);
    const uint32_t snb = (value >> fi::kCrSnbShift) & 0xFu;
    for (uint32_t s = 0; s < 2; ++s) {
      if (ahrs::stm32::kNvSectors[s] != snb) continue;
      if (protected_[s]) return error(fi::kSrWrperr);
      if (cut_now()) {
        const uint32_t done = static_cast<uint32_t>(rng_() % sectors_[s].size());
        for (uint32_t i = 0; i < done; ++i) sectors_[s][i] = 0xFFFFFFFFu;
        sectors_[s][done] = static_cast<uint32_t>(rng_()) | sectors_[s][done];
        throw PowerCut{};
      }
      sectors_[s].assign(kSectorBytes / 4, 0xFFFFFFFFu);
      return finish_op();
    }
    throw std::logic_error("erase of a sector the NV store does not own");
  }

  std::vector<uint32_t> sectors_[2];
  uint32_t cr_ = fi::kCrLock;
  uint32_t sr_ = 0;
  uint32_t key_stage_ = 0;
  bool lockout_ = false;
  uint32_t busy_reads_ = 0;
  bool protected_[2] = {false, false};
  bool stuck_busy_ = false;
  bool keys_rejected_ = false;
  uint64_t ops_ = 0;
  uint64_t cut_at_ = 0;
  std::mt19937 rng_{12345};
};

}  // namespace stm32_test
