// The two-slot calibration store: newest valid slot wins, corrupt slots are reported and never
// used, and a power loss at any byte of a store or an erase never loses (or resurrects) a
// calibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "ahrs/app/cal_store.hpp"
#include "fakes.hpp"

using ahrs::app::CalibrationRecord;
using ahrs::app::CalSource;
using ahrs::app::CalStore;
using ahrs::app::kSlotBytes;
using ahrs::app::kSlotUsedBytes;
using ahrs::app::SlotFault;
using ahrs::app::SlotState;
using ahrs::app::StoreStatus;

namespace {

CalibrationRecord make_record(float tag) {
  CalibrationRecord r{};
  for (int i = 0; i < 9; ++i) r.genes.s[i] = tag * 0.01f * static_cast<float>(i + 1);
  r.norm = {{tag, -tag, 2.0f * tag}, 500.0f + tag};
  r.fitness_rms = 0.02f;
  r.generations = 7500;
  r.seed = 0x1234567800000000ull + static_cast<uint64_t>(tag);
  r.dataset_id = static_cast<uint32_t>(tag);
  r.dataset_crc = 0xCAFEF00Du;
  r.sample_count = 4096;
  r.source = CalSource::on_device_ga;
  return r;
}

bool same(const CalibrationRecord& a, const CalibrationRecord& b) {
  return std::memcmp(a.genes.s, b.genes.s, sizeof a.genes.s) == 0 &&
         std::memcmp(a.norm.centre, b.norm.centre, sizeof a.norm.centre) == 0 &&
         a.norm.scale == b.norm.scale && a.fitness_rms == b.fitness_rms &&
         a.generations == b.generations && a.seed == b.seed && a.dataset_id == b.dataset_id &&
         a.dataset_crc == b.dataset_crc && a.sample_count == b.sample_count &&
         a.source == b.source;
}

// What a fresh boot sees in this memory.
struct Boot {
  explicit Boot(fw_test::MemNv& nv) : store(nv) { store.scan(); }
  CalStore store;
};

}  // namespace

TEST(FirmwareStore, EmptyMemoryHasNoCalibrationAndNoCorruption) {
  for (uint8_t fill : {uint8_t{0xFF}, uint8_t{0x00}}) {
    fw_test::MemNv nv(4096, fill);
    Boot b(nv);
    CalibrationRecord r;
    EXPECT_FALSE(b.store.load(r));
    EXPECT_EQ(b.store.newest(), -1);
    EXPECT_EQ(b.store.corrupt_slots(), 0u);
    EXPECT_EQ(b.store.slot(0).state, SlotState::empty);
    EXPECT_EQ(b.store.slot(1).state, SlotState::empty);
  }
}

TEST(FirmwareStore, StoresAlternateSlotsWithRisingSequence) {
  fw_test::MemNv nv(4096);
  CalStore s(nv);
  s.scan();
  for (int k = 1; k <= 5; ++k) {
    ASSERT_EQ(s.store(make_record(static_cast<float>(k))), StoreStatus::ok);
    const int expect_slot = (k - 1) % 2;
    EXPECT_EQ(s.newest(), expect_slot);
    EXPECT_EQ(s.slot(expect_slot).sequence, static_cast<uint32_t>(k));
    Boot b(nv);
    CalibrationRecord r;
    ASSERT_TRUE(b.store.load(r));
    EXPECT_TRUE(same(r, make_record(static_cast<float>(k)))) << "after store " << k;
    if (k >= 2) {
      EXPECT_EQ(b.store.slot(1 - expect_slot).sequence, static_cast<uint32_t>(k - 1));
    }
  }
}

TEST(FirmwareStore, RecordRoundTripsEveryField) {
  fw_test::MemNv nv(256);
  CalStore s(nv);
  s.scan();
  CalibrationRecord rec = make_record(7.0f);
  rec.source = CalSource::host_upload;
  rec.seed = 0xFEDCBA9876543210ull;
  ASSERT_EQ(s.store(rec), StoreStatus::ok);
  Boot b(nv);
  CalibrationRecord r;
  ASSERT_TRUE(b.store.load(r));
  EXPECT_TRUE(same(r, rec));
}

TEST(FirmwareStore, CorruptNewestSlotIsReportedAndTheOlderOneUsed) {
  // Each kind of damage to the newest slot (slot 1, sequence 2).
  struct Case {
    uint32_t offset;
    SlotFault fault;
  };
  const Case cases[] = {
      {0, SlotFault::bad_magic}, {4, SlotFault::bad_version}, {6, SlotFault::bad_length},
      {8, SlotFault::bad_crc},   {30, SlotFault::bad_crc},    {kSlotUsedBytes - 1, SlotFault::bad_crc}};
  for (const Case& c : cases) {
    fw_test::MemNv nv(4096);
    CalStore s(nv);
    s.scan();
    ASSERT_EQ(s.store(make_record(1)), StoreStatus::ok);
    ASSERT_EQ(s.store(make_record(2)), StoreStatus::ok);
    nv.mem[kSlotBytes + c.offset] ^= 0x40;
    Boot b(nv);
    EXPECT_EQ(b.store.slot(1).state, SlotState::corrupt) << "offset " << c.offset;
    EXPECT_EQ(b.store.slot(1).fault, c.fault) << "offset " << c.offset;
    EXPECT_EQ(b.store.corrupt_slots(), 1u);
    CalibrationRecord r;
    ASSERT_TRUE(b.store.load(r));
    EXPECT_TRUE(same(r, make_record(1))) << "offset " << c.offset;
    // The next store overwrites the corrupt slot, not the good one.
    ASSERT_EQ(b.store.store(make_record(3)), StoreStatus::ok);
    EXPECT_EQ(b.store.newest(), 1);
    EXPECT_EQ(b.store.slot(1).sequence, 2u);
    EXPECT_EQ(b.store.slot(0).state, SlotState::valid);
  }
}

TEST(FirmwareStore, ValidCrcWithImpossibleValueIsCorrupt) {
  // A record whose CRC is right but whose scale is not positive is never applied.
  fw_test::MemNv nv(4096);
  CalStore s(nv);
  s.scan();
  CalibrationRecord bad = make_record(1);
  bad.norm.scale = -1.0f;
  ASSERT_NE(s.store(bad), StoreStatus::ok);
  Boot b(nv);
  EXPECT_EQ(b.store.slot(0).state, SlotState::corrupt);
  EXPECT_EQ(b.store.slot(0).fault, SlotFault::bad_payload);
  CalibrationRecord r;
  EXPECT_FALSE(b.store.load(r));
}

TEST(FirmwareStore, PowerLossAtEveryByteOfAStoreKeepsThePreviousCalibration) {
  for (int existing = 0; existing <= 2; ++existing) {
    fw_test::MemNv base(4096);
    {
      CalStore s(base);
      s.scan();
      for (int k = 1; k <= existing; ++k) ASSERT_EQ(s.store(make_record(static_cast<float>(k))), StoreStatus::ok);
    }
    const CalibrationRecord next = make_record(9);
    const uint32_t target = existing == 1 ? kSlotBytes : 0;  // the slot not holding the newest
    // The memory after a complete store, to tell a cut that still left every byte right.
    fw_test::MemNv complete = base;
    {
      CalStore s(complete);
      s.scan();
      ASSERT_EQ(s.store(next), StoreStatus::ok);
    }
    const ahrs::app::SlotInfo before = Boot(base).store.slot(target / kSlotBytes);
    for (uint32_t cut = 0; cut <= kSlotUsedBytes; ++cut) {
      fw_test::MemNv nv = base;
      nv.cut_after = cut;
      CalStore s(nv);
      s.scan();
      const StoreStatus st = s.store(next);
      nv.cut_after = -1;
      nv.dead = false;  // power back: boot
      Boot b(nv);
      CalibrationRecord r;
      EXPECT_EQ(st, cut < kSlotUsedBytes ? StoreStatus::write_failed : StoreStatus::ok) << "cut " << cut;
      // Bytes after the cut that already held their new value (e.g. a CRC byte equal to the
      // erased 0xFF) make the store complete in effect; only then may the new record load.
      const bool effectively_complete =
          std::equal(base.mem.begin() + target + cut, base.mem.begin() + target + kSlotUsedBytes,
                     complete.mem.begin() + target + cut);
      if (effectively_complete) {
        ASSERT_TRUE(b.store.load(r)) << "cut " << cut;
        EXPECT_TRUE(same(r, next)) << "cut " << cut;
        continue;
      }
      if (existing == 0) {
        EXPECT_FALSE(b.store.load(r)) << "cut " << cut;
      } else {
        ASSERT_TRUE(b.store.load(r)) << "cut " << cut;
        EXPECT_TRUE(same(r, make_record(static_cast<float>(existing)))) << "cut " << cut;
      }
      // The interrupted slot is corrupt, or, when the cut came before the first byte that
      // differs, exactly what it held before (empty, or the older record with its sequence).
      const ahrs::app::SlotInfo& now = b.store.slot(target / kSlotBytes);
      if (now.state != SlotState::corrupt) {
        EXPECT_EQ(now.state, before.state) << "cut " << cut;
        EXPECT_EQ(now.sequence, before.sequence) << "cut " << cut;
      }
      if (cut > 12) {
        EXPECT_EQ(now.state, SlotState::corrupt) << "cut " << cut;
      }
    }
  }
}

TEST(FirmwareStore, EraseBlanksBothSlots) {
  fw_test::MemNv nv(4096);
  CalStore s(nv);
  s.scan();
  ASSERT_EQ(s.store(make_record(1)), StoreStatus::ok);
  ASSERT_EQ(s.store(make_record(2)), StoreStatus::ok);
  ASSERT_EQ(s.erase(), StoreStatus::ok);
  Boot b(nv);
  CalibrationRecord r;
  EXPECT_FALSE(b.store.load(r));
  EXPECT_EQ(b.store.corrupt_slots(), 0u);
  // After an erase the sequence starts again and slot 0 is used.
  ASSERT_EQ(b.store.store(make_record(3)), StoreStatus::ok);
  EXPECT_EQ(b.store.newest(), 0);
}

TEST(FirmwareStore, PowerLossAtEveryByteOfAnEraseNeverBringsBackTheOlderCalibration) {
  fw_test::MemNv base(4096);
  {
    CalStore s(base);
    s.scan();
    ASSERT_EQ(s.store(make_record(1)), StoreStatus::ok);
    ASSERT_EQ(s.store(make_record(2)), StoreStatus::ok);
  }
  for (uint32_t cut = 0; cut < 2 * kSlotBytes; ++cut) {
    fw_test::MemNv nv = base;
    nv.cut_after = cut;
    CalStore s(nv);
    s.scan();
    EXPECT_EQ(s.erase(), StoreStatus::write_failed) << "cut " << cut;
    nv.cut_after = -1;
    nv.dead = false;
    Boot b(nv);
    CalibrationRecord r;
    if (b.store.load(r)) {
      EXPECT_TRUE(same(r, make_record(2))) << "cut " << cut;
    }
    if (cut < kSlotBytes) {
      EXPECT_TRUE(b.store.load(r)) << "newest kept while the older is blanked, cut " << cut;
    }
  }
}

TEST(FirmwareStore, TooSmallMemoryRefusesToStore) {
  fw_test::MemNv nv(2 * kSlotBytes - 1);
  CalStore s(nv);
  s.scan();
  EXPECT_EQ(s.store(make_record(1)), StoreStatus::nv_too_small);
  EXPECT_EQ(s.erase(), StoreStatus::nv_too_small);
}
