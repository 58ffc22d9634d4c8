#include "ahrs/app/cal_store.hpp"

#include "ahrs/protocol/crc32c.hpp"
#include "le.hpp"

namespace ahrs::app {
namespace {

// Erased flash reads 0xFF; a fresh emulator file or RAM may read 0x00. Either is "empty".
bool uniform(const uint8_t* p, uint32_t n, uint8_t v) {
  for (uint32_t i = 0; i < n; ++i)
    if (p[i] != v) return false;
  return true;
}

}  // namespace

const char* slot_fault_text(SlotFault f) {
  switch (f) {
    case SlotFault::none: return "ok";
    case SlotFault::bad_magic: return "bad magic";
    case SlotFault::bad_version: return "unknown format version";
    case SlotFault::bad_length: return "bad length";
    case SlotFault::bad_crc: return "CRC mismatch";
    case SlotFault::bad_payload: return "value out of range";
    case SlotFault::unreadable: return "read failed";
  }
  return "unknown fault";
}

void CalStore::read_slot(uint32_t i) {
  SlotInfo& s = slots_[i];
  s = SlotInfo{};
  if (!nv_.read(i * kSlotBytes, buf_, kSlotBytes)) {
    s.state = SlotState::corrupt;
    s.fault = SlotFault::unreadable;
    return;
  }
  if (uniform(buf_, kSlotBytes, 0xFF) || uniform(buf_, kSlotBytes, 0x00)) return;  // empty
  s.state = SlotState::corrupt;
  if (le::get_u32(buf_) != kStoreMagic) { s.fault = SlotFault::bad_magic; return; }
  if (le::get_u16(buf_ + 4) != kStoreVersion) { s.fault = SlotFault::bad_version; return; }
  if (le::get_u16(buf_ + 6) != kRecordBytes) { s.fault = SlotFault::bad_length; return; }
  const uint32_t crc_at = kSlotHeaderBytes + kRecordBytes;
  if (ahrs::protocol::crc32c(buf_, crc_at) != le::get_u32(buf_ + crc_at)) { s.fault = SlotFault::bad_crc; return; }
  if (!record_decode(buf_ + kSlotHeaderBytes, records_[i])) { s.fault = SlotFault::bad_payload; return; }
  s.state = SlotState::valid;
  s.sequence = le::get_u32(buf_ + 8);
}

void CalStore::scan() {
  newest_ = -1;
  for (uint32_t i = 0; i < kSlotCount; ++i) {
    slots_[i] = SlotInfo{};
    if (!fits()) continue;
    read_slot(i);
    if (slots_[i].state != SlotState::valid) continue;
    if (newest_ < 0 || slots_[i].sequence > slots_[newest_].sequence) newest_ = static_cast<int>(i);
  }
}

bool CalStore::load(CalibrationRecord& out) const {
  if (newest_ < 0) return false;
  out = records_[newest_];
  return true;
}

uint32_t CalStore::corrupt_slots() const {
  uint32_t n = 0;
  for (const SlotInfo& s : slots_) n += s.state == SlotState::corrupt ? 1u : 0u;
  return n;
}

StoreStatus CalStore::store(const CalibrationRecord& rec, int slot) {
  if (!fits()) return StoreStatus::nv_too_small;
  scan();  // act on what the memory holds now, not on a stale view
  const uint32_t target = slot == 0 || slot == 1 ? static_cast<uint32_t>(slot) : newest_ == 0 ? 1u : 0u;
  const uint32_t sequence = newest_ < 0 ? 1u : slots_[newest_].sequence + 1u;
  last_target_ = target;
  for (uint8_t& b : buf_) b = 0xFF;
  le::put_u32(buf_, kStoreMagic);
  le::put_u16(buf_ + 4, kStoreVersion);
  le::put_u16(buf_ + 6, static_cast<uint16_t>(kRecordBytes));
  le::put_u32(buf_ + 8, sequence);
  record_encode(rec, buf_ + kSlotHeaderBytes);
  const uint32_t crc_at = kSlotHeaderBytes + kRecordBytes;
  le::put_u32(buf_ + crc_at, ahrs::protocol::crc32c(buf_, crc_at));
  const uint32_t crc_expected = ahrs::protocol::crc32c(buf_, kSlotUsedBytes);
  // One write from the magic to the CRC: the CRC lands last. The slot's tail is never written.
  const bool written = nv_.write(target * kSlotBytes, buf_, kSlotUsedBytes);
  StoreStatus st = StoreStatus::ok;
  if (!written) {
    st = StoreStatus::write_failed;
  } else if (!nv_.read(target * kSlotBytes, buf_, kSlotUsedBytes)) {
    st = StoreStatus::read_failed;
  } else if (ahrs::protocol::crc32c(buf_, kSlotUsedBytes) != crc_expected) {
    st = StoreStatus::verify_failed;
  }
  scan();
  if (st == StoreStatus::ok && slots_[target].state != SlotState::valid) st = StoreStatus::verify_failed;
  return st;
}

StoreStatus CalStore::erase(int slot, uint32_t& erased) {
  erased = 0;
  if (!fits()) return StoreStatus::nv_too_small;
  scan();
  // Older (or only non-newest) slot first, the newest last.
  const uint32_t first = newest_ == 0 ? 1u : 0u;
  uint32_t order[kSlotCount] = {first, 1u - first};
  uint32_t n = kSlotCount;
  if (slot == 0 || slot == 1) {
    order[0] = static_cast<uint32_t>(slot);
    n = 1;
  }
  for (uint8_t& b : buf_) b = 0xFF;
  StoreStatus st = StoreStatus::ok;
  for (uint32_t k = 0; k < n; ++k) {
    last_target_ = order[k];
    if (!nv_.write(order[k] * kSlotBytes, buf_, kSlotBytes)) {
      st = StoreStatus::write_failed;
      break;
    }
    erased |= 1u << order[k];
  }
  scan();
  for (uint32_t k = 0; k < n && st == StoreStatus::ok; ++k)
    if (slots_[order[k]].state != SlotState::empty) st = StoreStatus::verify_failed;
  return st;
}

}  // namespace ahrs::app
