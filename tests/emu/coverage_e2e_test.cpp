// The coverage gate end to end on ahrs-emu: a manoeuvre with too little coverage is refused with the
// coverage reason instead of applied (so it can never be stored); the ±30° manoeuvre of a vehicle
// that cannot tumble, fitted with the accelerometer term, gives the heading within 1° RMS on the
// emulator's turntable; and the host replay stays bit-identical with the accelerometer term and
// with a reduced model chosen by coverage. Reduced generations keep each case short.
#include <signal.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ahrs/core/quality.hpp"
#include "e2e_support.hpp"
#include "emu_client.hpp"

namespace core = ahrs::core;
using namespace emu_test;

namespace {

// Bit-identical host replay of the board's last run (the board's own cal_start mapping).
void expect_replay_identical(Client& c, const proto::CalResult& r) {
  Download d;
  download(c, d);
  ASSERT_FALSE(testing::Test::HasFatalFailure());
  ASSERT_EQ(d.crc, r.dataset_crc);
  const Replay h = replay(d);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(h.norm.centre[i], r.centre[i])) << i;
  EXPECT_TRUE(same_bits(h.norm.scale, r.scale));
  for (int i = 0; i < 9; ++i)
    EXPECT_TRUE(same_bits(h.result.genes.s[i], r.genes[i]))
        << "gene " << i << ": host " << h.result.genes.s[i] << " board " << r.genes[i];
  EXPECT_TRUE(same_bits(h.result.fitness.sse, r.sse));
  EXPECT_TRUE(same_bits(h.result.fitness.rms, r.rms));
}

// The heading the board reports while the turntable holds it at (heading, pitch, roll): the
// mean of 20 samples after the slew has settled.
double held_heading(Client& c, float heading, float pitch, float roll) {
  proto::Turntable t;
  t.mode = proto::TurntableMode::hold;
  t.heading_deg = heading;
  t.pitch_deg = pitch;
  t.roll_deg = roll;
  c.command(t);
  // The samples queued before the ack are from before the command: at --speed 40 a host that
  // lags 0.3 s behind (a loaded machine) holds 12 s of them, so timing the slew from the first
  // of those averaged headings taken mid-slew (16° RMS, 46° max, seen under a full ctest run).
  c.clear_events();
  proto::HeadingSample h;
  EXPECT_TRUE(c.wait_event(h, 5.0));
  const uint64_t t0 = h.device_time_us;
  double sx = 0, sy = 0;
  int n = 0;
  while (n < 20) {
    if (!c.wait_event(h, 5.0)) {
      ADD_FAILURE() << "no heading samples";
      return 0;
    }
    if (h.device_time_us < t0 + 14000000) continue;  // slew (up to ~10 s) and settling (2 s)
    sx += std::cos(h.heading_deg * M_PI / 180);
    sy += std::sin(h.heading_deg * M_PI / 180);
    ++n;
  }
  return std::atan2(sy, sx) * 180 / M_PI;
}

double wrap180(double e) { return e - 360.0 * std::ceil((e - 180.0) / 360.0); }

}  // namespace

TEST(CoverageE2E, TooLittleCoverageIsRefusedForCoverageAndNotApplied) {
  TempDir dir("coverage-refused");
  // A heavy vehicle that barely pitches or rolls (±3°): the vertical genes are not determined.
  EmuProcess emu({"--link", dir / "board", "--speed", "40", "--preset", "rouv", "--envelope",
                  "3", "--seed", "5"});
  Client c(dir / "board");
  c.hello();
  proto::CalStart s = cal_start(2048, 1500, 9);
  s.gene_mask = proto::kAllGenes;
  const proto::CalResult r = wait_result(c, c.command(s), 120.0);
  EXPECT_EQ(r.status, proto::ErrorCode::coverage) << proto::error_code_text(r.status);
  EXPECT_NE(r.quality_reasons & proto::quality_bit(proto::ErrorCode::coverage), 0u);
  EXPECT_EQ(r.gene_mask, proto::kAllGenes);
  // The figure is the gate's: the share of direction cells hit times the share of the fitted
  // genes the samples determine. At ±3° few or none of the nine are determined, so it is far
  // below the full model's minimum share (0.25, core::GateLimits); the reduced model below,
  // which these samples do determine, reads more.
  EXPECT_GE(r.coverage, 0.0f);
  EXPECT_LT(r.coverage, core::GateLimits{}.coverage_min_full);
  std::printf("envelope 3 deg, all nine genes: coverage %.3f, status 0x%02x, reasons 0x%08x\n",
              r.coverage, static_cast<unsigned>(r.status), r.quality_reasons);
  // Nothing became active, so nothing can be stored.
  proto::CalStateReply st;
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
  EXPECT_EQ(st.state, proto::CalState::none);
  EXPECT_FALSE(c.call(proto::CalStore{}, st, n));
  EXPECT_EQ(n.code, proto::ErrorCode::not_calibrated);

  // Gene mask 0: the board fits the model its coverage determines, the yaw-only reduced one,
  // says so, and the host replays that choice bit for bit.
  s.gene_mask = 0;
  const proto::CalResult red = wait_result(c, c.command(s), 120.0);
  EXPECT_EQ(red.gene_mask, core::kYawGenes);
  EXPECT_GT(red.coverage, r.coverage);
  EXPECT_EQ(red.status, proto::ErrorCode::ok) << proto::error_code_text(red.status);
  for (int g : {core::kDx2, core::kK20, core::kK21, core::kK22}) EXPECT_EQ(red.genes[g], 0.0f) << g;
  expect_replay_identical(c, red);
  if (red.status == proto::ErrorCode::ok) {
    ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
    EXPECT_EQ(st.params.gene_mask, core::kYawGenes);  // never reported as all nine
  }
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(CoverageE2E, Envelope30WithTheAccelerometerTermGivesTheHeadingWithin1Degree) {
  TempDir dir("coverage-accel");
  EmuProcess emu({"--link", dir / "board", "--speed", "40", "--preset", "rouv", "--envelope",
                  "30", "--seed", "7"});
  Client c(dir / "board");
  c.hello();
  proto::CalStart s = cal_start(4096, 3000, 11);
  s.use_accelerometer = true;
  s.accel_weight = 4.0f;
  const proto::CalResult r = wait_result(c, c.command(s), 180.0);
  ASSERT_EQ(r.status, proto::ErrorCode::ok)
      << proto::error_code_text(r.status) << " reasons " << r.quality_reasons;
  EXPECT_EQ(r.gene_mask, proto::kAllGenes);
  EXPECT_GT(r.dip_deg, 0.0f);
  std::printf("envelope 30 deg with the accelerometer term: coverage %.3f, rms %.4f, dip %.2f "
              "deg spread %.2f deg\n",
              r.coverage, r.rms, r.dip_deg, r.dip_spread_deg);
  expect_replay_identical(c, r);

  // The compass swing on the turntable: 8 headings level and 8 at 15° of pitch and roll.
  proto::HeadingStream hs;
  hs.enable = true;
  hs.divider = 1;
  c.command(hs);
  double sq = 0, worst = 0;
  int n = 0;
  for (float tilt : {0.0f, 15.0f}) {
    for (int k = 0; k < 8; ++k) {
      const float heading = 22.5f + 45.0f * k;
      const double e = wrap180(heading - held_heading(c, heading, tilt, -tilt));
      sq += e * e;
      worst = std::fmax(worst, std::fabs(e));
      ++n;
    }
  }
  const double rms = std::sqrt(sq / n);
  std::printf("envelope 30 deg, accelerometer term: heading error %.3f deg RMS, %.3f max over %d "
              "holds\n",
              rms, worst, n);
  EXPECT_LT(rms, 1.0);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}
