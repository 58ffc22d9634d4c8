// Tilt-compensated heading against hand-computed cases (PROTOCOL.md conventions: x forward,
// y right, z down, accelerometer +1 g on z when level) and against an independent rotation model.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/app/heading.hpp"

using ahrs::app::Attitude;
using ahrs::app::tilt_compensated;
using ahrs::app::wrap_360;
using ahrs::core::Vec3f;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRad = kPi / 180.0;

// Smallest signed difference of two headings, degrees.
double angle_diff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

// Body-frame gravity direction and field for a board at yaw ψ, pitch θ, roll φ (aerospace
// Z-Y-X order) in a field of inclination I pointing north and down: v_body = Rᵀ v_ned, with
// R = Rz(ψ)·Ry(θ)·Rx(φ). Written out in double, independent of the code under test.
struct Scene {
  Vec3f acc, field;
};
Scene scene(double yaw_deg, double pitch_deg, double roll_deg, double incl_deg) {
  const double y = yaw_deg * kRad, p = pitch_deg * kRad, r = roll_deg * kRad;
  const double cy = std::cos(y), sy = std::sin(y), cp = std::cos(p), sp = std::sin(p);
  const double cr = std::cos(r), sr = std::sin(r);
  const double R[3][3] = {
      {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
      {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
      {-sp, cp * sr, cp * cr}};
  const double m[3] = {std::cos(incl_deg * kRad), 0.0, std::sin(incl_deg * kRad)};
  const double g[3] = {0.0, 0.0, 1.0};
  double bm[3], bg[3];
  for (int i = 0; i < 3; ++i) {
    bm[i] = R[0][i] * m[0] + R[1][i] * m[1] + R[2][i] * m[2];
    bg[i] = R[0][i] * g[0] + R[1][i] * g[1] + R[2][i] * g[2];
  }
  return {{float(bg[0]), float(bg[1]), float(bg[2])}, {float(bm[0]), float(bm[1]), float(bm[2])}};
}

}  // namespace

TEST(FirmwareHeading, LevelCardinalPointsByHand) {
  // Level board (a = +z), field of inclination 60° (cos 0.5, sin 0.866).
  const Vec3f a{0, 0, 1};
  EXPECT_NEAR(tilt_compensated(a, {0.5f, 0.0f, 0.866f}).heading_deg, 0.0f, 1e-4f);    // north
  EXPECT_NEAR(tilt_compensated(a, {0.0f, -0.5f, 0.866f}).heading_deg, 90.0f, 1e-4f);  // east: north on the left
  EXPECT_NEAR(tilt_compensated(a, {-0.5f, 0.0f, 0.866f}).heading_deg, 180.0f, 1e-4f); // south
  EXPECT_NEAR(tilt_compensated(a, {0.0f, 0.5f, 0.866f}).heading_deg, 270.0f, 1e-4f);  // west
  const Attitude lv = tilt_compensated(a, {0.5f, 0.0f, 0.866f});
  EXPECT_EQ(lv.pitch_deg, 0.0f);
  EXPECT_EQ(lv.roll_deg, 0.0f);
}

TEST(FirmwareHeading, LevelEachQuadrantByHand) {
  // Heading ψ level: body field (h cos ψ, −h sin ψ, v). Quadrant centres 45°, 135°, 225°, 315°
  // and off-centre values 30°, 120°, 210°, 300° (cos 30° = 0.8660254, sin 30° = 0.5).
  const Vec3f a{0, 0, 1};
  const float c45 = 0.70710678f;
  EXPECT_NEAR(tilt_compensated(a, {c45, -c45, 2.0f}).heading_deg, 45.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {-c45, -c45, 2.0f}).heading_deg, 135.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {-c45, c45, 2.0f}).heading_deg, 225.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {c45, c45, 2.0f}).heading_deg, 315.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {0.8660254f, -0.5f, 1.0f}).heading_deg, 30.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {-0.5f, -0.8660254f, 1.0f}).heading_deg, 120.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {-0.8660254f, 0.5f, 1.0f}).heading_deg, 210.0f, 1e-4f);
  EXPECT_NEAR(tilt_compensated(a, {0.5f, 0.8660254f, 1.0f}).heading_deg, 300.0f, 1e-4f);
}

TEST(FirmwareHeading, PitchedNoseUpByHand) {
  // Heading north, nose up 30°, inclination 60°: the field lies exactly along body z,
  // b = (cos30·cos60 − sin30·sin60, 0, sin30·cos60 + cos30·sin60) = (0, 0, 1), and gravity
  // a = (−sin30, 0, cos30). Without tilt compensation the heading would be undefined.
  const Attitude t = tilt_compensated({-0.5f, 0.0f, 0.8660254f}, {0.0f, 0.0f, 1.0f});
  EXPECT_NEAR(t.pitch_deg, 30.0f, 1e-4f);
  EXPECT_NEAR(t.roll_deg, 0.0f, 1e-4f);
  EXPECT_NEAR(angle_diff(t.heading_deg, 0.0), 0.0, 1e-3);
}

TEST(FirmwareHeading, RolledRightWingDownByHand) {
  // Heading east, roll 90° right wing down: body y points down and body z points to the board's
  // left, which is north. So a = (0, 1, 0) and, inclination 60°, b = (0, sin 60°, cos 60°).
  const Attitude t = tilt_compensated({0.0f, 1.0f, 0.0f}, {0.0f, 0.866f, 0.5f});
  EXPECT_NEAR(t.roll_deg, 90.0f, 1e-4f);
  EXPECT_NEAR(t.pitch_deg, 0.0f, 1e-4f);
  EXPECT_NEAR(t.heading_deg, 90.0f, 1e-3f);
}

TEST(FirmwareHeading, TiltedEveryQuadrantAgainstARotationModel) {
  for (double yaw : {10.0, 80.0, 100.0, 170.0, 190.0, 260.0, 280.0, 350.0})
    for (double pitch : {-60.0, -25.0, 0.0, 20.0, 45.0, 75.0})
      for (double roll : {-150.0, -40.0, 0.0, 35.0, 120.0}) {
        const Scene s = scene(yaw, pitch, roll, 70.0);
        const Attitude t = tilt_compensated(s.acc, s.field);
        EXPECT_NEAR(angle_diff(t.heading_deg, yaw), 0.0, 2e-3) << yaw << " " << pitch << " " << roll;
        EXPECT_NEAR(t.pitch_deg, pitch, 2e-3);
        EXPECT_NEAR(angle_diff(t.roll_deg, roll), 0.0, 2e-3);
        EXPECT_GE(t.heading_deg, 0.0f);
        EXPECT_LT(t.heading_deg, 360.0f);
      }
}

TEST(FirmwareHeading, ScaleOfEitherVectorDoesNotMatter) {
  const Scene s = scene(123.0, 17.0, -33.0, 65.0);
  const Attitude ref = tilt_compensated(s.acc, s.field);
  const Attitude big = tilt_compensated({s.acc.x * 4096, s.acc.y * 4096, s.acc.z * 4096},
                                        {s.field.x * 480, s.field.y * 480, s.field.z * 480});
  EXPECT_NEAR(big.heading_deg, ref.heading_deg, 1e-3f);
  EXPECT_NEAR(big.pitch_deg, ref.pitch_deg, 1e-3f);
  EXPECT_NEAR(big.roll_deg, ref.roll_deg, 1e-3f);
}

TEST(FirmwareHeading, WrapsToZeroToThreeSixty) {
  EXPECT_EQ(wrap_360(0.0f), 0.0f);
  EXPECT_EQ(wrap_360(360.0f), 0.0f);
  EXPECT_EQ(wrap_360(-90.0f), 270.0f);
  EXPECT_EQ(wrap_360(725.0f), 5.0f);
  EXPECT_EQ(wrap_360(-1e-6f), 0.0f);  // rounds to 360: must read north, not 360
  EXPECT_EQ(tilt_compensated({0, 0, 1}, {1.0f, 1e-9f, 0.5f}).heading_deg, 0.0f);
}
