// The emulator's turntable: slew, settle, hold and resume of the calibration manoeuvre.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/physics/board.hpp"

namespace {

using namespace ahrs::physics;

constexpr uint64_t kMs = 1000;
constexpr uint64_t kS = 1000000;

double angle_between(const Mat3& a, const Mat3& b) {
  // Rotation angle of a·bᵀ.
  const Mat3 r = a * transpose(b);
  const double c = (r.m[0][0] + r.m[1][1] + r.m[2][2] - 1.0) / 2.0;
  return std::acos(std::fmax(-1.0, std::fmin(1.0, c))) * 180.0 / M_PI;
}

double wrap180(double d) {
  d = std::fmod(d, 360.0);
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

PhysicsConfig config() {
  PhysicsConfig c{};
  EXPECT_EQ(physics_preset("clean", EarthField{}, c), ConfigError::ok);
  c.mag.sigma = c.acc.sigma = c.gyro.sigma = 0.0f;
  return c;
}

TEST(Turntable, SlewsWithinItsRateThenSettlesOnTheTarget) {
  const PhysicsConfig c = config();
  SimulatedBoard b(c, 1);
  b.truth(3 * kS);
  b.hold(123.0f, 5.0f, -3.0f);
  double max_rate = 0, early_offset = 0;
  uint64_t arrived = 0;
  BoardTruth settled{};
  for (uint64_t t = 3 * kS; t < 30 * kS; t += 10 * kMs) {
    const BoardTruth tr = b.truth(t);
    if (tr.mode == MotionMode::slewing) {
      // Each Euler rate is limited; the body rate can combine them.
      max_rate = std::fmax(max_rate, std::sqrt(double(dot(tr.rate_dps, tr.rate_dps))));
      continue;
    }
    EXPECT_EQ(tr.mode, MotionMode::holding);
    if (arrived == 0) arrived = t;
    // Overshoot right after arrival, gone within 2 s.
    if (t <= arrived + 300 * kMs)
      early_offset = std::fmax(early_offset, std::fabs(wrap180(tr.mount.heading * kDegPerRad - 123.0)));
    if (t == arrived + 2 * kS) settled = tr;
  }
  ASSERT_GT(arrived, 3 * kS + 200 * kMs);
  EXPECT_LT(arrived, 3 * kS + 15 * kS);
  EXPECT_LT(max_rate, 30.0 * std::sqrt(3.0) + 1.0);
  EXPECT_GT(max_rate, 20.0);  // it does move at a realistic speed
  EXPECT_GT(early_offset, 0.05);
  EXPECT_LT(early_offset, 0.31);
  EXPECT_NEAR(wrap180(settled.mount.heading * kDegPerRad - 123.0), 0.0, 0.005);
  EXPECT_NEAR(settled.mount.pitch * kDegPerRad, 5.0, 0.005);
  EXPECT_NEAR(settled.mount.roll * kDegPerRad, -3.0, 0.005);
  EXPECT_LT(std::sqrt(double(dot(settled.rate_dps, settled.rate_dps))), 0.01);
  EXPECT_NEAR(settled.heading_deg, 123.0, 0.005);
}

TEST(Turntable, AttitudeNeverJumpsThroughHoldAndResume) {
  PhysicsConfig c = config();
  c.mount_yaw_deg = -4.0f;
  SimulatedBoard b(c, 1);
  const uint64_t dt = 10 * kMs;
  Mat3 prev = dcm_from_euler(b.truth(0).board);
  bool held = false, resumed = false, back = false;
  for (uint64_t t = dt; t < 60 * kS; t += dt) {
    if (t == 5 * kS) b.hold(270.0f, -10.0f, 15.0f);
    if (t == 7 * kS) b.hold(10.0f, 0.0f, 0.0f);  // a new command while slewing
    if (t == 30 * kS) b.resume_manoeuvre();
    const BoardTruth tr = b.truth(t);
    held |= tr.mode == MotionMode::holding;
    resumed |= tr.mode == MotionMode::returning;
    back |= resumed && tr.mode == MotionMode::manoeuvre;
    const Mat3 now = dcm_from_euler(tr.board);
    // The manoeuvre peaks near 135 °/s: 1.35° per 10 ms; nothing may step further.
    EXPECT_LT(angle_between(now, prev), 1.6) << "t " << t;
    prev = now;
  }
  EXPECT_TRUE(held);
  EXPECT_TRUE(resumed);
  EXPECT_TRUE(back);
}

TEST(Turntable, ResumeContinuesTheManoeuvreWhereItStopped) {
  const PhysicsConfig c = config();
  SimulatedBoard b(c, 1);
  SimulatedBoard ref(c, 1);
  b.truth(4 * kS);
  b.hold(0.0f, 0.0f, 0.0f);
  b.truth(4 * kS);
  b.truth(20 * kS);
  b.resume_manoeuvre();
  b.truth(20 * kS);
  uint64_t t = 20 * kS;
  while (b.truth(t).mode != MotionMode::manoeuvre) t += kMs;
  // From here on b runs the manoeuvre delayed by the time it spent away: (t - 4 s).
  for (uint64_t s = 0; s < 5 * kS; s += 250 * kMs) {
    const BoardTruth x = b.truth(t + s);
    const BoardTruth y = ref.truth(4 * kS + s);
    EXPECT_LT(angle_between(dcm_from_euler(x.board), dcm_from_euler(y.board)), 0.05);
  }
}

TEST(Turntable, PitchIsClippedToNinetyDegrees) {
  const PhysicsConfig c = config();
  SimulatedBoard b(c, 1);
  b.hold(45.0f, 120.0f, 0.0f);
  b.truth(0);
  const BoardTruth tr = b.truth(60 * kS);
  EXPECT_NEAR(tr.gravity_g.x, -1.0, 1e-4);
}

}  // namespace
