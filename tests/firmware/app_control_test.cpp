// Calibration control through the protocol: cancel, busy, field validation, timeouts, dataset
// requests out of range, host uploads and the NV store/erase commands across reboots, with a
// corrupt slot and a power loss mid-store.
#include <gtest/gtest.h>

#include <cstring>

#include "ahrs/app/cal_store.hpp"
#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using proto::ErrorCode;

namespace {

Bench manoeuvre_bench() {
  return Bench([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
}

proto::CalStart settings(uint16_t samples = 256, uint32_t generations = 60) {
  proto::CalStart s;
  s.dataset_size = samples;
  s.generations = generations;
  s.seed = 9;
  return s;
}

std::optional<proto::CalResult> poll_until_result(Bench& b, uint64_t step_us, int max_polls = 100000) {
  for (int i = 0; i < max_polls; ++i) {
    b.clock.t_us += step_us;
    b.poll();
    const auto r = b.events_of<proto::CalResult>();
    if (!r.empty()) return r.back();
  }
  return std::nullopt;
}

proto::CalSet upload(float k00 = 0.05f, float centre_x = 12.0f) {
  proto::CalSet set;
  set.params.source = proto::CalSource::host_upload;
  set.params.method = proto::FitMethod::lm;
  set.params.genes[ahrs::core::kK00] = k00;
  set.params.genes[ahrs::core::kDx1] = -0.02f;
  set.params.centre[0] = centre_x;
  set.params.scale = 480;
  set.params.rms = 0.011f;
  set.params.dataset_id = 77;
  return set;
}

// Payload offset of the scalar field called `want` (cal_start has only scalar fields).
struct OffsetOf {
  const char* want;
  uint16_t pos = 0, found = proto::kNoOffset;
  template <class T>
  void operator()(const T&, const char* name) {
    if (std::strcmp(name, want) == 0 && found == proto::kNoOffset) found = pos;
    pos = static_cast<uint16_t>(pos + (std::is_same_v<T, bool> ? 1 : sizeof(T)));
  }
};

}  // namespace

TEST(FirmwareControl, CancelWhileCollectingAndWhileFitting) {
  Bench b = manoeuvre_bench();
  b.hello();
  expect_nack(b.request(proto::CalCancel{}), ErrorCode::not_running);
  expect_nack(b.request(proto::CalResultGet{}), ErrorCode::no_dataset);

  const uint32_t id = expect_ack(b.request(settings(256))).value;
  b.run_for(500000, 10000);
  ASSERT_TRUE(b.app->job().collecting());
  EXPECT_EQ(b.app->job().dataset_id(), id);
  expect_ack(b.request(proto::CalCancel{}));
  auto r = poll_until_result(b, 1000, 5);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ErrorCode::cancelled);
  EXPECT_FALSE(b.app->job().active());
  EXPECT_EQ(b.app->cal_state(), proto::CalState::none);

  b.events.clear();
  expect_ack(b.request(settings(256, 100000)));
  while (b.app->job().collecting()) b.run_for(10000, 10000);
  b.run_for(30000, 3000);  // a few GA slices
  ASSERT_TRUE(b.app->job().fitting());
  expect_ack(b.request(proto::CalCancel{}));
  r = poll_until_result(b, 1000, 5);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ErrorCode::cancelled);
  EXPECT_FALSE(b.app->poll());  // no GA work left
  EXPECT_EQ(b.app->cal_state(), proto::CalState::none);
  EXPECT_EQ(b.events_of<proto::CalProgress>().back().phase, proto::CalPhase::cancelled);
  // The collected dataset stays available to the host.
  EXPECT_TRUE(b.request(proto::DatasetInfoGet{})->is<proto::DatasetInfo>());
}

TEST(FirmwareControl, BusyWhileARunIsActive) {
  Bench b = manoeuvre_bench();
  b.hello();
  expect_ack(b.request(settings()));
  expect_nack(b.request(settings()), ErrorCode::busy);
  proto::SetSampleRate rate;
  rate.rate_hz = 50;
  expect_nack(b.request(rate), ErrorCode::busy);
  expect_nack(b.request(upload()), ErrorCode::busy);
  expect_nack(b.request(proto::CalStore{}), ErrorCode::busy);
  expect_nack(b.request(proto::CalErase{}), ErrorCode::busy);
  EXPECT_TRUE(b.request(proto::Ping{})->is<proto::PingReply>());
  EXPECT_TRUE(b.request(proto::CalGet{})->is<proto::CalStateReply>());
}

TEST(FirmwareControl, CalStartFieldsAreCheckedAndNamedByOffset) {
  Bench b = manoeuvre_bench();
  b.hello();
  struct Case {
    void (*edit)(proto::CalStart&);
    const char* what;
  };
  const Case cases[] = {
      {[](proto::CalStart& s) { s.dataset_size = 8; }, "dataset_size"},
      {[](proto::CalStart& s) { s.dataset_size = 4097; }, "dataset_size"},
      {[](proto::CalStart& s) { s.sample_divider = 0; }, "sample_divider"},
      {[](proto::CalStart& s) { s.gene_mask = 0x0200; }, "gene_mask"},  // a tenth gene
      {[](proto::CalStart& s) { s.population = 65; }, "population"},
      {[](proto::CalStart& s) { s.subset = 300; }, "subset"},
      {[](proto::CalStart& s) { s.generations = 0; }, "generations"},
      {[](proto::CalStart& s) { s.elite = 31; }, "elite"},
      {[](proto::CalStart& s) { s.tolerance = 0.2f; }, "tolerance"},
      {[](proto::CalStart& s) { s.bound_gain = 1.0f; }, "bound_gain"},
      {[](proto::CalStart& s) { s.use_accelerometer = true; }, "accel_weight"},  // weight 0
      {[](proto::CalStart& s) { s.accel_weight = -1; }, "accel_weight"},
      {[](proto::CalStart& s) { s.min_angle_deg = 61; }, "min_angle_deg"},
      {[](proto::CalStart& s) { s.min_angle_deg = -1; }, "min_angle_deg"},
      {[](proto::CalStart& s) { s.coverage_target = 1.5f; }, "coverage_target"},
  };
  for (const Case& c : cases) {
    proto::CalStart s = settings();
    c.edit(s);
    const proto::Nack n = expect_nack(b.request(s), ErrorCode::bad_value);
    // The offset names the field: the byte position of that field in the encoded message.
    OffsetOf f{c.what};
    proto::CalStart::fields(f, s);
    const uint16_t expect = f.found;
    ASSERT_NE(expect, proto::kNoOffset) << c.what;
    EXPECT_EQ(n.offset, expect) << c.what;
    EXPECT_FALSE(b.app->job().active()) << c.what;
  }
}

TEST(FirmwareControl, CollectionTimesOutWhenTheSensorFails) {
  Bench b([](uint64_t) { return attitude_reading(0, 0, 0); });
  b.hello();
  b.sensors.fail = true;  // the sensor stops answering
  proto::CalStart s = settings(256);
  s.collect_timeout_s = 1;
  expect_ack(b.request(s));
  const auto r = poll_until_result(b, 10000, 200);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ErrorCode::collect_timeout);
  EXPECT_EQ(b.events_of<proto::CalProgress>().back().phase, proto::CalPhase::failed);
  EXPECT_EQ(b.app->job().dataset().count, 0u);
  EXPECT_GE(b.app->counters().sensor_failures, 99u);
  bool warned = false;
  for (const auto& l : b.events_of<proto::Log>()) warned |= l.code == proto::log_code::sensor_fault;
  EXPECT_TRUE(warned);
  EXPECT_EQ(b.app->cal_state(), proto::CalState::none);
}

TEST(FirmwareControl, SampleDividerKeepsEveryNthReading) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(100, 20);
  s.sample_divider = 3;
  const uint64_t t_start = b.clock.t_us;
  expect_ack(b.request(s));
  ASSERT_TRUE(poll_until_result(b, 10000, 1000));
  const ahrs::core::Dataset& d = b.app->job().dataset();
  ASSERT_EQ(d.count, 100u);
  // Consecutive kept samples are three 100 Hz ticks apart in the script.
  uint64_t k0 = 0;
  for (uint64_t k = t_start / 10000; k < t_start / 10000 + 10; ++k)
    if (manoeuvre_reading(k * 10000, Distortion{}).mag[0] == d.samples[0].mag[0]) k0 = k;
  for (uint32_t i = 0; i < d.count; ++i)
    ASSERT_EQ(manoeuvre_reading((k0 + 3 * i) * 10000, Distortion{}).mag[1], d.samples[i].mag[1]) << i;
}

TEST(FirmwareControl, CoverageTargetEndsCollectionEarly) {
  // The scripted manoeuvre spirals from pole to pole: after about half of its 4096 points the
  // lower hemisphere is still missing, so a target of 100 % needs nearly all of them while
  // 75 % is reached about three quarters of the way.
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(4096, 200);
  s.coverage_target = 0.75f;
  expect_ack(b.request(s));
  const auto r = poll_until_result(b, 100000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ErrorCode::ok) << proto::error_code_text(r->status);
  EXPECT_LT(r->dataset_count, 4096 * 7 / 8);
  EXPECT_GT(r->dataset_count, 4096 / 2);
  EXPECT_GE(r->coverage, 0.75f);
  EXPECT_EQ(b.app->job().dataset().count, r->dataset_count);
}

TEST(FirmwareControl, GivenFieldStrengthSetsTheScale) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalStart s = settings(512, 20);
  s.field_ut = 50.0f;  // 500 counts at 0.1 µT per count
  expect_ack(b.request(s));
  const auto r = poll_until_result(b, 10000);
  ASSERT_TRUE(r);
  EXPECT_FLOAT_EQ(r->scale, 500.0f);
  s.field_ut = -1.0f;
  expect_nack(b.request(s), ErrorCode::bad_value);
}

TEST(FirmwareControl, DatasetRequestsOutOfRange) {
  Bench b = manoeuvre_bench();
  b.hello();
  expect_nack(b.request(proto::DatasetInfoGet{}), ErrorCode::no_dataset);
  proto::DatasetRead rd;
  rd.dataset_id = 1;
  expect_nack(b.request(rd), ErrorCode::no_dataset);
  const uint32_t id = expect_ack(b.request(settings(100, 20))).value;
  ASSERT_TRUE(poll_until_result(b, 10000, 1000));
  rd.dataset_id = id + 1;
  EXPECT_EQ(expect_nack(b.request(rd), ErrorCode::no_dataset).detail, id);
  rd.dataset_id = id;
  rd.count = 0;
  expect_nack(b.request(rd), ErrorCode::bad_value);
  rd.count = 21;
  expect_nack(b.request(rd), ErrorCode::bad_value);
  rd.count = 20;
  rd.offset = 81;
  expect_nack(b.request(rd), ErrorCode::bad_value);
  rd.offset = 80;
  EXPECT_EQ(b.request(rd)->as<proto::DatasetChunk>().count, 20);
}

TEST(FirmwareControl, HostUploadIsCheckedAndApplied) {
  Bench b = manoeuvre_bench();
  b.hello();
  proto::CalSet bad = upload();
  bad.params.source = proto::CalSource::none;
  expect_nack(b.request(bad), ErrorCode::bad_value);
  bad = upload();
  bad.params.scale = 0;
  expect_nack(b.request(bad), ErrorCode::bad_value);
  bad = upload(1.2f);  // 1 - k00 < 0: mirrored x axis
  const proto::Nack n = expect_nack(b.request(bad), ErrorCode::mirror_solution);
  EXPECT_EQ(n.detail, static_cast<uint32_t>(ahrs::core::kK00));  // the gene at fault
  EXPECT_EQ(b.app->cal_state(), proto::CalState::none);

  expect_ack(b.request(upload()));
  const proto::CalStateReply st = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(st.state, proto::CalState::active);
  EXPECT_EQ(st.active_slot, proto::kNoSlot);
  EXPECT_EQ(st.params.source, proto::CalSource::host_upload);
  EXPECT_EQ(st.params.method, proto::FitMethod::lm);
  EXPECT_FLOAT_EQ(st.params.genes[ahrs::core::kK00], 0.05f);
  EXPECT_FLOAT_EQ(st.params.centre[0], 12.0f);
  EXPECT_FLOAT_EQ(st.params.scale, 480.0f);
  EXPECT_EQ(st.params.dataset_id, 77u);
}

TEST(FirmwareControl, StoreSurvivesRebootAndEraseRemovesIt) {
  Bench b = manoeuvre_bench();
  b.hello();
  expect_nack(b.request(proto::CalStore{}), ErrorCode::not_calibrated);
  expect_ack(b.request(upload()));
  auto r = b.request(proto::CalStore{});
  ASSERT_TRUE(r && r->is<proto::CalStored>());
  EXPECT_EQ(r->as<proto::CalStored>().slot, 0);
  EXPECT_EQ(r->as<proto::CalStored>().sequence, 1u);
  EXPECT_EQ(b.app->cal_state(), proto::CalState::stored);
  expect_ack(b.request(upload(0.07f)));
  EXPECT_EQ(b.app->cal_state(), proto::CalState::active);  // a new one, not stored yet
  r = b.request(proto::CalStore{});
  EXPECT_EQ(r->as<proto::CalStored>().slot, 1);  // the slot not holding the newest
  EXPECT_EQ(r->as<proto::CalStored>().sequence, 2u);

  b.reboot();
  proto::Info info = b.hello();
  EXPECT_EQ(info.cal_state, proto::CalState::stored);
  EXPECT_EQ(info.slots[0].state, proto::SlotState::valid);
  EXPECT_EQ(info.slots[1].state, proto::SlotState::valid);
  EXPECT_EQ(info.slots[1].sequence, 2u);
  proto::CalStateReply st = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(st.active_slot, 1);
  EXPECT_FLOAT_EQ(st.params.genes[ahrs::core::kK00], 0.07f);
  EXPECT_EQ(st.params.source, proto::CalSource::host_upload);

  proto::CalErase one;
  one.slot = 1;
  EXPECT_EQ(expect_ack(b.request(one)).value, 2u);
  EXPECT_EQ(b.app->cal_state(), proto::CalState::active);  // still applied, no longer stored
  proto::CalErase both;
  EXPECT_EQ(expect_ack(b.request(both)).value, 3u);
  proto::CalErase bad;
  bad.slot = 2;
  expect_nack(b.request(bad), ErrorCode::bad_value);
  b.reboot();
  info = b.hello();
  EXPECT_EQ(info.cal_state, proto::CalState::none);
  EXPECT_EQ(info.slots[0].state, proto::SlotState::empty);
  EXPECT_EQ(info.slots[1].state, proto::SlotState::empty);
}

TEST(FirmwareControl, CorruptSlotIsReportedAtBootAndNeverUsed) {
  Bench b = manoeuvre_bench();
  b.hello();
  expect_ack(b.request(upload(0.05f)));
  ASSERT_TRUE(b.request(proto::CalStore{})->is<proto::CalStored>());
  expect_ack(b.request(upload(0.09f)));
  ASSERT_TRUE(b.request(proto::CalStore{})->is<proto::CalStored>());
  b.nv.mem[ahrs::app::kSlotBytes + 40] ^= 0x01;  // one bit of the newest record (slot 1)
  b.reboot();
  b.poll();
  bool reported = false;
  for (const auto& l : b.events_of<proto::Log>())
    if (l.code == proto::log_code::slot_corrupt) {
      reported = true;
      EXPECT_EQ(l.level, proto::LogLevel::warning);
      EXPECT_NE(std::strstr(l.text, "1"), nullptr) << l.text;
    }
  EXPECT_TRUE(reported);
  const proto::Info info = b.hello();
  EXPECT_EQ(info.slots[1].state, proto::SlotState::corrupt);
  EXPECT_EQ(info.slots[0].state, proto::SlotState::valid);
  EXPECT_EQ(info.cal_state, proto::CalState::stored);
  const proto::CalStateReply st = b.request(proto::CalGet{})->as<proto::CalStateReply>();
  EXPECT_EQ(st.active_slot, 0);
  EXPECT_FLOAT_EQ(st.params.genes[ahrs::core::kK00], 0.05f);  // the older, intact one
}

TEST(FirmwareControl, PowerLossMidStoreKeepsThePreviousCalibration) {
  for (int64_t cut : {0, 1, 11, 12, 50, 98}) {
    Bench b = manoeuvre_bench();
    b.hello();
    expect_ack(b.request(upload(0.05f)));
    ASSERT_TRUE(b.request(proto::CalStore{})->is<proto::CalStored>());
    expect_ack(b.request(upload(0.09f)));
    b.nv.cut_after = cut;
    const proto::Nack n = expect_nack(b.request(proto::CalStore{}), ErrorCode::storage_failure);
    EXPECT_EQ(n.detail, 1u);  // the slot being written: the one not holding the newest
    b.nv.cut_after = -1;
    b.nv.dead = false;
    b.reboot();
    b.hello();
    const auto reply = b.request(proto::CalGet{});
    ASSERT_TRUE(reply);
    const proto::CalStateReply st = reply->as<proto::CalStateReply>();
    EXPECT_EQ(st.state, proto::CalState::stored) << cut;
    EXPECT_FLOAT_EQ(st.params.genes[ahrs::core::kK00], 0.05f) << cut;
  }
}
