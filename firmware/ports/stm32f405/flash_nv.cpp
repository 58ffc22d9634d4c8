#include "flash_nv.hpp"

namespace ahrs::stm32 {
namespace {

constexpr uint32_t kWords = kNvRegionBytes / 4;
static_assert(kNvRegionBytes % 4 == 0, "regions are whole words");

}  // namespace

bool FlashNv::read(uint32_t offset, uint8_t* buf, uint32_t n) {
  if (offset > size() || n > size() - offset) return false;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t at = offset + i;
    const uint32_t region = at / kNvRegionBytes;
    const uint32_t byte = at % kNvRegionBytes;
    const uint32_t word = bus_.read32(kNvSectorBase[region] + (byte & ~3u));
    buf[i] = static_cast<uint8_t>(word >> (8 * (byte & 3u)));
  }
  return true;
}

bool FlashNv::write(uint32_t offset, const uint8_t* buf, uint32_t n) {
  if (offset > size() || n > size() - offset) return false;
  last_error_ = FlashError::none;
  while (n > 0) {
    const uint32_t region = offset / kNvRegionBytes;
    const uint32_t at = offset % kNvRegionBytes;
    const uint32_t part = n < kNvRegionBytes - at ? n : kNvRegionBytes - at;
    if (!write_region(region, at, buf, part)) return false;
    offset += part;
    buf += part;
    n -= part;
  }
  return true;
}

bool FlashNv::write_region(uint32_t region, uint32_t at, const uint8_t* buf, uint32_t n) {
  uint32_t now[kWords];
  uint32_t next[kWords];
  const uint32_t base = kNvSectorBase[region];
  for (uint32_t w = 0; w < kWords; ++w) now[w] = next[w] = bus_.read32(base + 4 * w);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t byte = at + i;
    const uint32_t shift = 8 * (byte & 3u);
    uint32_t& w = next[byte / 4];
    w = (w & ~(0xFFu << shift)) | (static_cast<uint32_t>(buf[i]) << shift);
  }
  bool needs_erase = false;
  for (uint32_t w = 0; w < kWords; ++w)
    if ((next[w] & now[w]) != next[w]) needs_erase = true;  // a bit must go from 0 to 1

  if (!unlock()) return false;
  bool ok = true;
  if (needs_erase) {
    ok = erase_sector(region);
    for (uint32_t w = 0; w < kWords; ++w) now[w] = 0xFFFFFFFFu;
  }
  for (uint32_t w = 0; ok && w < kWords; ++w)
    if (next[w] != now[w]) ok = program_word(base + 4 * w, next[w]);
  lock();
  return ok;
}

bool FlashNv::unlock() {
  if ((bus_.read32(flash_if::kCr) & flash_if::kCrLock) != 0) {
    bus_.write32(flash_if::kKeyr, flash_if::kKey1);
    bus_.write32(flash_if::kKeyr, flash_if::kKey2);
  }
  if ((bus_.read32(flash_if::kCr) & flash_if::kCrLock) != 0) {
    last_error_ = FlashError::locked;
    return false;
  }
  // Errors left by an earlier operation would otherwise be taken for this one's.
  bus_.write32(flash_if::kSr, flash_if::kSrErrors | flash_if::kSrEop);
  return true;
}

void FlashNv::lock() {
  bus_.write32(flash_if::kCr, flash_if::kCrLock);
}

bool FlashNv::wait_idle() {
  for (uint32_t i = 0; i < busy_polls_; ++i)
    if ((bus_.read32(flash_if::kSr) & flash_if::kSrBsy) == 0) return true;
  last_error_ = FlashError::busy_timeout;
  return false;
}

// After an operation: idle, no error flag (cleared for the next one), CR back to 0, and for a
// program the word reads back as written.
bool FlashNv::finish(uint32_t address, uint32_t expect, bool check_word) {
  const bool idle = wait_idle();
  const uint32_t sr = bus_.read32(flash_if::kSr);
  bus_.write32(flash_if::kSr, flash_if::kSrErrors | flash_if::kSrEop);
  bus_.write32(flash_if::kCr, 0);
  if (!idle) return false;
  if ((sr & flash_if::kSrWrperr) != 0) {
    last_error_ = FlashError::write_protected;
    return false;
  }
  if ((sr & flash_if::kSrErrors) != 0) {
    last_error_ = FlashError::programming;
    return false;
  }
  if (check_word && bus_.read32(address) != expect) {
    last_error_ = FlashError::verify;
    return false;
  }
  return true;
}

bool FlashNv::erase_sector(uint32_t region) {
  if (!wait_idle()) return false;
  const uint32_t cr = flash_if::kCrSer | (kNvSectors[region] << flash_if::kCrSnbShift) |
                      flash_if::kCrPsizeX32;
  bus_.write32(flash_if::kCr, cr);
  bus_.write32(flash_if::kCr, cr | flash_if::kCrStrt);
  ++erases_;
  return finish(0, 0, false);
}

bool FlashNv::program_word(uint32_t address, uint32_t value) {
  if (!wait_idle()) return false;
  bus_.write32(flash_if::kCr, flash_if::kCrPg | flash_if::kCrPsizeX32);
  bus_.write32(address, value);
  return finish(address, value, true);
}

const char* flash_error_text(FlashError e) {
  switch (e) {
    case FlashError::none:
      return "none";
    case FlashError::locked:
      return "flash control register stays locked";
    case FlashError::busy_timeout:
      return "flash busy for too long";
    case FlashError::write_protected:
      return "sector write-protected";
    case FlashError::programming:
      return "programming error flag";
    case FlashError::verify:
      return "word reads back wrong";
  }
  return "?";
}

}  // namespace ahrs::stm32
