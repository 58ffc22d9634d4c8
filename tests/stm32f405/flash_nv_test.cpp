// The STM32F405's flash NV store (firmware/ports/stm32f405/flash_nv.*) under the App's two-slot
// calibration store, on a host model of the flash interface (flash_model.hpp): stores and reads
// back across resets, survives a power cut at every erase and every word program of a store and
// of an erase, and reports each error of the flash interface as a failed write, never a hang.
#include <gtest/gtest.h>

#include <cstring>

#include "ahrs/app/cal_store.hpp"
#include "flash_model.hpp"
#include "flash_nv.hpp"

namespace stm32_test {
namespace {

using ahrs::app::CalibrationRecord;
using ahrs::app::CalSource;
using ahrs::app::CalStore;
using ahrs::app::SlotState;
using ahrs::app::StoreStatus;
using ahrs::stm32::FlashError;
using ahrs::stm32::FlashNv;

CalibrationRecord make_record(float tag) {
  CalibrationRecord r{};
  for (int i = 0; i < 9; ++i) r.genes.s[i] = tag * 0.01f * static_cast<float>(i + 1);
  r.norm = {{tag, -tag, 2.0f * tag}, 500.0f + tag};
  r.fitness_rms = 0.02f;
  r.generations = 600;
  r.seed = 1000 + static_cast<uint64_t>(tag);
  r.dataset_id = static_cast<uint32_t>(tag);
  r.sample_count = 4096;
  r.source = CalSource::on_device_ga;
  return r;
}

// The tag of the record the store would load at boot, 0 for none.
float loaded_tag(FlashModel& flash) {
  FlashNv nv(flash);
  CalStore store(nv);
  store.scan();
  CalibrationRecord r;
  if (!store.load(r)) return 0;
  return r.norm.centre[0];
}

TEST(Stm32FlashNv, StoresAndReadsBackAcrossResets) {
  FlashModel flash;
  {
    FlashNv nv(flash);
    CalStore store(nv);
    store.scan();
    EXPECT_EQ(store.slot(0).state, SlotState::empty);
    EXPECT_EQ(store.slot(1).state, SlotState::empty);
    for (int k = 1; k <= 5; ++k) ASSERT_EQ(store.store(make_record(static_cast<float>(k))), StoreStatus::ok) << k;
    // The first store of each slot lands on erased flash; every later one erases first.
    EXPECT_EQ(nv.erases(), 3u);
    EXPECT_TRUE(flash.locked()) << "the control register is locked after every write";
  }
  flash.power_on();
  EXPECT_EQ(loaded_tag(flash), 5.0f);
  // Bytes beyond the slots stay erased: each slot's sector holds that slot alone.
  EXPECT_EQ(flash.word(0, ahrs::app::kSlotBytes / 4), 0xFFFFFFFFu);
}

TEST(Stm32FlashNv, ProgrammingOnlyClearsBitsSoARewriteErases) {
  FlashModel flash;
  FlashNv nv(flash);
  const uint8_t a[4] = {0x0F, 0xF0, 0x00, 0xFF};
  const uint8_t b[4] = {0xF0, 0x0F, 0xFF, 0x00};
  ASSERT_TRUE(nv.write(0, a, 4));
  EXPECT_EQ(nv.erases(), 0u);
  ASSERT_TRUE(nv.write(0, b, 4));
  EXPECT_EQ(nv.erases(), 1u);
  uint8_t back[4];
  ASSERT_TRUE(nv.read(0, back, 4));
  EXPECT_EQ(std::memcmp(back, b, 4), 0);
  // Clearing more bits needs no erase.
  const uint8_t c[4] = {0x00, 0x0F, 0x0F, 0x00};
  ASSERT_TRUE(nv.write(0, c, 4));
  EXPECT_EQ(nv.erases(), 1u);
  ASSERT_TRUE(nv.read(0, back, 4));
  EXPECT_EQ(std::memcmp(back, c, 4), 0);
}

// Two stored calibrations (tags 1 and 2, one per slot), then the operation under test with a
// power cut at its n-th flash operation, for every n until one completes.
// Returns how many cuts there were (operations before the one that completed).
template <class Op, class Check>
int cut_everywhere(Op op, Check check) {
  FlashModel base;
  int cuts = 0;
  {
    FlashNv nv(base);
    CalStore store(nv);
    store.scan();
    EXPECT_EQ(store.store(make_record(1)), StoreStatus::ok);
    EXPECT_EQ(store.store(make_record(2)), StoreStatus::ok);
  }
  const uint64_t start = base.operations();
  for (uint64_t n = 1;; ++n) {
    FlashModel flash = base;
    flash.power_on();
    flash.cut_at(start + n);
    bool cut = false;
    try {
      FlashNv nv(flash);
      CalStore store(nv);
      store.scan();
      op(store);
    } catch (const PowerCut&) {
      cut = true;
    }
    flash.power_on();
    check(loaded_tag(flash), cut, n);
    if (!cut) break;
    ++cuts;
  }
  return cuts;
}

TEST(Stm32FlashNv, APowerCutAnywhereInAStoreKeepsThePreviousCalibration) {
  const int cuts = cut_everywhere(
                 [](CalStore& s) { ASSERT_EQ(s.store(make_record(3)), StoreStatus::ok); },
                 [](float tag, bool cut, uint64_t n) {
                   if (cut)
                     EXPECT_TRUE(tag == 2.0f || tag == 3.0f) << "cut at operation " << n << ": " << tag;
                   else
                     EXPECT_EQ(tag, 3.0f);
                 });
  // The sector erase and every word of the slot (header, record, CRC).
  EXPECT_EQ(cuts, 1 + static_cast<int>(ahrs::app::kSlotUsedBytes / 4));
}

TEST(Stm32FlashNv, APowerCutAnywhereInAnEraseNeverBringsBackAnOlderCalibration) {
  const int cuts = cut_everywhere([](CalStore& s) { ASSERT_EQ(s.erase(), StoreStatus::ok); },
                 [](float tag, bool cut, uint64_t n) {
                   if (cut)
                     EXPECT_TRUE(tag == 2.0f || tag == 0.0f) << "cut at operation " << n << ": " << tag;
                   else
                     EXPECT_EQ(tag, 0.0f);
                 });
  EXPECT_EQ(cuts, 2) << "blanking a slot is one sector erase; both slots, two";
}

TEST(Stm32FlashNv, AWriteProtectedSectorFailsTheStoreAndLocks) {
  FlashModel flash;
  flash.protect(0);
  FlashNv nv(flash);
  CalStore store(nv);
  store.scan();
  EXPECT_EQ(store.store(make_record(1), 0), StoreStatus::write_failed);
  EXPECT_EQ(nv.last_error(), FlashError::write_protected);
  EXPECT_TRUE(flash.locked());
  EXPECT_EQ(store.store(make_record(1), 1), StoreStatus::ok) << "the other sector still works";
}

TEST(Stm32FlashNv, AFlashStuckBusyFailsInsteadOfHanging) {
  FlashModel flash;
  flash.stuck_busy(true);
  FlashNv nv(flash, 1000);
  const uint8_t b[4] = {1, 2, 3, 4};
  EXPECT_FALSE(nv.write(0, b, 4));
  EXPECT_EQ(nv.last_error(), FlashError::busy_timeout);
  EXPECT_TRUE(flash.locked());
}

TEST(Stm32FlashNv, RejectedKeysFailTheWrite) {
  FlashModel flash;
  flash.keys_rejected(true);
  FlashNv nv(flash);
  const uint8_t b[4] = {1, 2, 3, 4};
  EXPECT_FALSE(nv.write(0, b, 4));
  EXPECT_EQ(nv.last_error(), FlashError::locked);
  EXPECT_EQ(flash.word(0, 0), 0xFFFFFFFFu) << "nothing written";
}

TEST(Stm32FlashNv, OutOfRangeIsRefused) {
  FlashModel flash;
  FlashNv nv(flash);
  uint8_t b[4] = {};
  EXPECT_EQ(nv.size(), 2 * ahrs::app::kSlotBytes);
  EXPECT_FALSE(nv.read(nv.size() - 2, b, 4));
  EXPECT_FALSE(nv.write(nv.size(), b, 1));
}

}  // namespace
}  // namespace stm32_test
