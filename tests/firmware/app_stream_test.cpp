// Sampling and streams: the configured rate in device time, raw samples without sequence gaps,
// overflow of a full UART counted (and seen as a gap) instead of blocking, heading output with
// and without a calibration.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/app/sampler.hpp"
#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using ahrs::app::Sampler;
using proto::ErrorCode;

namespace {

double angle_diff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

}  // namespace

TEST(FirmwareSampler, TicksAtExactDeviceTimes) {
  Sampler s;
  ASSERT_TRUE(s.set_rate(30, 1000));
  Sampler::Tick t;
  std::vector<uint64_t> times;
  for (uint64_t now = 1000; now < 1001000 + 700; now += 700)
    while (s.due(now, t)) times.push_back(t.time_us);
  ASSERT_EQ(times.size(), 31u);  // 0 .. 30 periods of 33333.3 µs inside one second
  for (size_t k = 0; k < times.size(); ++k) EXPECT_EQ(times[k], 1000 + (k * 1000000) / 30);
  EXPECT_EQ(s.skipped(), 0u);
  EXPECT_FALSE(s.set_rate(0, 0));
  EXPECT_FALSE(s.set_rate(ahrs::app::kMaxRateHz + 1, 0));
}

TEST(FirmwareSampler, LateLoopCatchesUpThenSkipsOldTicks) {
  Sampler s;
  ASSERT_TRUE(s.set_rate(100, 0));
  Sampler::Tick t;
  // 50 ms late: the five missed ticks come one by one at their own times.
  std::vector<uint64_t> times;
  while (s.due(50000, t)) {
    times.push_back(t.time_us);
    EXPECT_EQ(t.skipped, 0u);
  }
  EXPECT_EQ(times, (std::vector<uint64_t>{0, 10000, 20000, 30000, 40000, 50000}));
  // 1 s late: more than kMaxCatchUpUs behind, so the old ticks are skipped and counted.
  ASSERT_TRUE(s.due(1050000, t));
  EXPECT_EQ(t.time_us, 1050000u);
  EXPECT_EQ(t.skipped, 99u);
  EXPECT_EQ(s.skipped(), 99u);
  EXPECT_FALSE(s.due(1050000, t));
}

TEST(FirmwareStreams, ThousandRawSamplesWithoutGap) {
  Bench b([](uint64_t t) { return attitude_reading(static_cast<double>(t) * 1e-5, 3, -2); });
  b.hello();
  proto::RawStream on;
  on.enable = true;
  expect_ack(b.request(on));
  const uint32_t first_seq = b.app->sample_sequence();  // the next sensor sample
  b.run_for(10000000, 700);  // 10 s of device time, polled every 0.7 ms
  const auto samples = b.events_of<proto::RawSample>();
  ASSERT_GE(samples.size(), 1000u);
  EXPECT_EQ(samples.front().sequence, first_seq);
  for (size_t i = 1; i < samples.size(); ++i) {
    ASSERT_EQ(samples[i].sequence, samples[i - 1].sequence + 1) << "gap at " << i;
    ASSERT_EQ(samples[i].device_time_us - samples[i - 1].device_time_us, 10000u) << i;
  }
  const proto::RawSample& s = samples[500];
  const ahrs::app::SensorReading expect = attitude_reading(static_cast<double>(s.device_time_us) * 1e-5, 3, -2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.mag[i], expect.mag[i]);
    EXPECT_EQ(s.acc[i], expect.acc[i]);
  }
  EXPECT_EQ(s.temperature_centi, 2150);
  EXPECT_FLOAT_EQ(s.mag_scale, 0.1f);
  EXPECT_EQ(b.app->counters().events_dropped, 0u);
  // Event seq counts every event frame: no gap either.
  const auto frames = b.frames_of<proto::RawSample>();
  for (size_t i = 1; i < frames.size(); ++i) ASSERT_EQ(frames[i]->header.seq, frames[i - 1]->header.seq + 1);
  // Stop: nothing more arrives.
  proto::RawStream off;
  expect_ack(b.request(off));
  const size_t n = b.events_of<proto::RawSample>().size();
  b.run_for(1000000);
  EXPECT_EQ(b.events_of<proto::RawSample>().size(), n);
}

TEST(FirmwareStreams, LatePollsCatchUpWithoutGaps) {
  // A main loop that comes round only every 300 ms (a busy emulator, a long flash write): the
  // samples due meanwhile are taken at their own device times, none is lost.
  Bench b([](uint64_t t) { return attitude_reading(static_cast<double>(t) * 1e-4, 0, 0); });
  b.hello();
  proto::RawStream on;
  on.enable = true;
  expect_ack(b.request(on));
  b.run_for(3000000, 300000);
  const auto s = b.events_of<proto::RawSample>();
  ASSERT_GE(s.size(), 290u);
  for (size_t i = 1; i < s.size(); ++i) {
    ASSERT_EQ(s[i].sequence, s[i - 1].sequence + 1);
    ASSERT_EQ(s[i].device_time_us - s[i - 1].device_time_us, 10000u);
    ASSERT_EQ(s[i].mag[0], attitude_reading(static_cast<double>(s[i].device_time_us) * 1e-4, 0, 0).mag[0]);
  }
  EXPECT_EQ(b.app->sampler().skipped(), 0u);
}

TEST(FirmwareStreams, NewSessionStopsTheStreams) {
  Bench b([](uint64_t) { return attitude_reading(0, 0, 0); });
  b.hello(0x10);
  proto::RawStream raw;
  raw.enable = true;
  expect_ack(b.request(raw));
  proto::HeadingStream heading;
  heading.enable = true;
  expect_ack(b.request(heading));
  b.run_for(100000);
  EXPECT_FALSE(b.events_of<proto::RawSample>().empty());
  EXPECT_FALSE(b.events_of<proto::HeadingSample>().empty());
  b.hello(0x20);  // another host takes over
  b.events.clear();
  b.run_for(200000);
  EXPECT_TRUE(b.events_of<proto::RawSample>().empty());
  EXPECT_TRUE(b.events_of<proto::HeadingSample>().empty());
}

TEST(FirmwareStreams, RateAndDividerApply) {
  Bench b([](uint64_t) { return attitude_reading(0, 0, 0); });
  b.hello();
  proto::SetSampleRate rate;
  rate.rate_hz = 250;
  EXPECT_EQ(expect_ack(b.request(rate)).value, 250u);
  proto::RawStream on;
  on.enable = true;
  on.divider = 5;
  expect_ack(b.request(on));
  b.run_for(1000000, 500);
  const auto s = b.events_of<proto::RawSample>();
  ASSERT_GE(s.size(), 49u);
  ASSERT_LE(s.size(), 51u);
  for (size_t i = 1; i < s.size(); ++i) {
    EXPECT_EQ(s[i].sequence - s[i - 1].sequence, 5u);
    EXPECT_EQ(s[i].device_time_us - s[i - 1].device_time_us, 20000u);
  }
  rate.rate_hz = 0;
  const proto::Nack n = expect_nack(b.request(rate), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, 0);
  EXPECT_EQ(n.detail, ahrs::app::kMaxRateHz);
  rate.rate_hz = ahrs::app::kMaxRateHz + 1;
  expect_nack(b.request(rate), ErrorCode::bad_value);
  on.divider = 0;
  expect_nack(b.request(on), ErrorCode::bad_value);
}

TEST(FirmwareStreams, FullUartDropsAndCountsInsteadOfBlocking) {
  Bench b([](uint64_t) { return attitude_reading(0, 0, 0); });
  b.hello();
  proto::SetSampleRate rate;
  rate.rate_hz = 1000;
  expect_ack(b.request(rate));
  proto::RawStream on;
  on.enable = true;
  expect_ack(b.request(on));
  // The link takes only 30 bytes per poll (ms): far less than 1000 samples/s (~74 KB/s) need.
  const uint32_t sampled_before = b.app->counters().samples;
  for (int i = 0; i < 2000; ++i) {
    b.uart.tx_room = 30;  // the host drains tx after every poll
    b.clock.t_us += 1000;
    b.poll();  // must return every time: nothing blocks
  }
  const auto s = b.events_of<proto::RawSample>();
  ASSERT_GT(s.size(), 100u);
  EXPECT_GT(b.app->counters().events_dropped, 100u);
  uint64_t gaps = 0;
  for (size_t i = 1; i < s.size(); ++i) {
    ASSERT_GT(s[i].sequence, s[i - 1].sequence);
    gaps += s[i].sequence - s[i - 1].sequence - 1;
  }
  EXPECT_GT(gaps, 0u);  // the host sees exactly where samples were lost
  EXPECT_EQ(b.app->counters().samples - sampled_before, 2000u);  // every tick still sampled
  // The link still answers: replies have a reserve in the queue.
  b.uart.tx_room = SIZE_MAX;
  b.clock.t_us += 1000;
  EXPECT_TRUE(b.request(proto::Ping{}, 1000, 20));
  // And a warning said frames were dropped.
  bool warned = false;
  for (const auto& l : b.events_of<proto::Log>()) warned |= l.code == proto::log_code::stream_overrun;
  EXPECT_TRUE(warned);
}

TEST(FirmwareStreams, HeadingStreamUncalibratedFollowsTheAttitude) {
  double yaw = 0, pitch = 0, roll = 0;
  Bench b([&](uint64_t) { return attitude_reading(yaw, pitch, roll); });
  b.hello();
  proto::HeadingStream on;
  on.enable = true;
  expect_ack(b.request(on));
  const double cases[][3] = {{35, 0, 0}, {125, 10, -5}, {215, -20, 15}, {305, 30, 40}, {350, -45, -60}};
  for (const auto& c : cases) {
    yaw = c[0];
    pitch = c[1];
    roll = c[2];
    b.events.clear();
    b.run_for(50000);
    const auto h = b.events_of<proto::HeadingSample>();
    ASSERT_FALSE(h.empty());
    // Counts are rounded to 0.1 µT of a 50 µT field: agreement within a few hundredths of a degree.
    EXPECT_NEAR(angle_diff(h.back().heading_deg, yaw), 0.0, 0.3) << yaw;
    EXPECT_NEAR(h.back().pitch_deg, pitch, 0.1);
    EXPECT_NEAR(angle_diff(h.back().roll_deg, roll), 0.0, 0.1);
    EXPECT_FALSE(h.back().calibrated);
    EXPECT_EQ(h.back().reference, proto::HeadingReference::magnetic);
  }
  // True north: declination added.
  on.reference = proto::HeadingReference::true_north;
  on.declination_deg = 12.5f;
  expect_ack(b.request(on));
  yaw = 355;
  pitch = roll = 0;
  b.events.clear();
  b.run_for(50000);
  const auto h = b.events_of<proto::HeadingSample>();
  ASSERT_FALSE(h.empty());
  EXPECT_NEAR(angle_diff(h.back().heading_deg, 7.5), 0.0, 0.3);
  EXPECT_EQ(h.back().reference, proto::HeadingReference::true_north);
  on.declination_deg = 181;
  expect_nack(b.request(on), ErrorCode::bad_value);
}

TEST(FirmwareStreams, HeadingUsesTheActiveCalibration) {
  // The sensor has a hard-iron offset of (+150, 0, 0) counts (15 µT) and a gain of 2 on y; a
  // calibration that undoes it makes the heading right again.
  double yaw = 0;
  Bench b([&](uint64_t) {
    ahrs::app::SensorReading r = attitude_reading(yaw, 0, 0);
    r.mag[0] = static_cast<int16_t>(r.mag[0] + 150);
    r.mag[1] = static_cast<int16_t>(r.mag[1] * 2);
    return r;
  });
  b.hello();
  proto::HeadingStream on;
  on.enable = true;
  expect_ack(b.request(on));
  yaw = 90;
  b.run_for(30000);
  auto h = b.events_of<proto::HeadingSample>();
  ASSERT_FALSE(h.empty());
  const double raw_error = std::fabs(angle_diff(h.back().heading_deg, yaw));
  EXPECT_GT(raw_error, 10.0);  // uncalibrated: far off

  // n = (counts - centre)/scale with centre (150, 0, 0), scale 500 counts; then
  // corrected = n - K·n: k11 = 0.5 halves y back.
  proto::CalSet set;
  set.params.source = proto::CalSource::host_upload;
  set.params.method = proto::FitMethod::lm;
  set.params.centre[0] = 150;
  set.params.scale = 500;
  set.params.genes[ahrs::core::kK11] = 0.5f;
  expect_ack(b.request(set));
  for (double y : {90.0, 200.0, 330.0}) {
    yaw = y;
    b.events.clear();
    b.run_for(30000);
    h = b.events_of<proto::HeadingSample>();
    ASSERT_FALSE(h.empty());
    EXPECT_TRUE(h.back().calibrated);
    EXPECT_NEAR(angle_diff(h.back().heading_deg, y), 0.0, 0.3) << y;
  }
}
