// Calibrations in non-volatile memory: two slots, so that a power loss at any byte while storing
// leaves the previous calibration valid.
//
// Slot i occupies bytes [i·kSlotBytes, (i+1)·kSlotBytes) of the NvStorage:
//   0  u32  magic 'AHCL' (0x4C434841 little-endian)
//   4  u16  format version (kStoreVersion)
//   6  u16  payload length (kRecordBytes)
//   8  u32  sequence number, +1 on every store
//  12  ...  payload: the CalibrationRecord (calibration.hpp, record_encode)
//  12+len   u32 CRC-32C over bytes [0, 12+len)
// All little-endian. A slot whose bytes are all 0xFF (or all 0x00) is empty; any other slot that
// fails a check is corrupt: reported, never used.
//
// A store writes the slot that does NOT hold the newest valid record, header to CRC in one pass,
// then reads it back. Cut short anywhere, that slot fails its CRC and the other one (the previous
// calibration, with the higher sequence of the two valid ones) is still what boot loads. Erase
// blanks the older slot first, then the newer, so an interrupted erase never brings back an
// older calibration.
#pragma once
#include <cstdint>

#include "ahrs/app/calibration.hpp"
#include "ahrs/hal/hal.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::app {

inline constexpr uint32_t kSlotCount = 2;
inline constexpr int kAnySlot = -1;
inline constexpr uint32_t kSlotBytes = 128;
inline constexpr uint32_t kStoreMagic = 0x4C434841u;  // "AHCL"
inline constexpr uint16_t kStoreVersion = 1;
inline constexpr uint32_t kSlotHeaderBytes = 12;
inline constexpr uint32_t kSlotUsedBytes = kSlotHeaderBytes + kRecordBytes + 4;
static_assert(kSlotUsedBytes <= kSlotBytes, "a calibration record fits in one slot");

using ahrs::protocol::SlotState;  // empty, valid, corrupt

// Why a slot is corrupt, for the boot report.
enum class SlotFault : uint8_t {
  none = 0,
  bad_magic = 1,
  bad_version = 2,
  bad_length = 3,
  bad_crc = 4,
  bad_payload = 5,  // CRC right but a value out of range (e.g. scale not positive)
  unreadable = 6,   // NvStorage::read failed
};

// Short English text for a fault ("CRC mismatch"), for the boot log (static, never null).
const char* slot_fault_text(SlotFault f);

struct SlotInfo {
  SlotState state = SlotState::empty;
  SlotFault fault = SlotFault::none;
  uint32_t sequence = 0;  // valid slots only
};

enum class StoreStatus : uint8_t {
  ok = 0,
  nv_too_small = 1,   // the NvStorage cannot hold two slots
  write_failed = 2,   // NvStorage::write returned false (e.g. power loss)
  verify_failed = 3,  // read back differs from what was written
  read_failed = 4,
};

class CalStore {
 public:
  explicit CalStore(NvStorage& nv) : nv_(nv) {}

  // Reads both slots and classifies them. Call at boot and after every store/erase.
  void scan();

  const SlotInfo& slot(uint32_t i) const { return slots_[i]; }
  // Index of the newest valid slot, or -1 when none is valid.
  int newest() const { return newest_; }
  // The newest valid record; false when there is none.
  [[nodiscard]] bool load(CalibrationRecord& out) const;
  uint32_t corrupt_slots() const;

  // slot kAnySlot: the slot not holding the newest valid record (power-loss safe). An explicit
  // slot is written as asked, even over the newest valid record (the host's choice).
  [[nodiscard]] StoreStatus store(const CalibrationRecord& rec, int slot = kAnySlot);
  // Blanks one slot, or both with kAnySlot (older first). erased: bit i set for slot i blanked.
  [[nodiscard]] StoreStatus erase(int slot, uint32_t& erased);
  [[nodiscard]] StoreStatus erase() {
    uint32_t erased = 0;
    return erase(kAnySlot, erased);
  }
  // The slot the last store or erase wrote (or was writing when it failed).
  uint32_t last_target() const { return last_target_; }

 private:
  bool fits() const { return nv_.size() >= kSlotCount * kSlotBytes; }
  void read_slot(uint32_t i);

  NvStorage& nv_;
  SlotInfo slots_[kSlotCount]{};
  CalibrationRecord records_[kSlotCount]{};  // decoded payload of each valid slot
  int newest_ = -1;
  uint32_t last_target_ = 0;
  uint8_t buf_[kSlotBytes]{};  // one slot image, 128 B
};

}  // namespace ahrs::app
