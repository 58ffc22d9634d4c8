// Unit tests of the emulator's sensor physics (firmware/physics): field, distortion, counts,
// accelerometer and gyro against the attitude, truth heading, presets and noise.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ahrs/physics/board.hpp"

namespace {

using namespace ahrs::physics;

PhysicsConfig preset(const char* name) {
  PhysicsConfig c{};
  EXPECT_EQ(physics_preset(name, EarthField{}, c), ConfigError::ok) << name;
  return c;
}

PhysicsConfig noiseless(const char* name) {
  PhysicsConfig c = preset(name);
  c.mag.sigma = c.acc.sigma = c.gyro.sigma = 0.0f;
  return c;
}

double norm(Vec3 v) { return std::sqrt(double(dot(v, v))); }

double angle_deg(Vec3 a, Vec3 b) {
  const double c = dot(a, b) / (norm(a) * norm(b));
  return std::acos(std::fmax(-1.0, std::fmin(1.0, c))) * 180.0 / M_PI;
}

double wrap180(double d) {
  d = std::fmod(d, 360.0);
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

constexpr uint64_t kMs = 1000;
constexpr uint64_t kS = 1000000;

TEST(Physics, FieldHasConfiguredStrengthAndDip) {
  PhysicsConfig c = noiseless("clean");
  c.field = EarthField{48.0f, 63.0f, 4.0f};
  SimulatedBoard b(c, 1);
  for (uint64_t t = 0; t < 60 * kS; t += 137 * kMs) {
    const BoardTruth tr = b.truth(t);
    EXPECT_NEAR(norm(tr.field_ut), 48.0, 1e-3);
    // Dip: the angle between the field and the horizontal plane, i.e. 90° minus its angle to
    // gravity (down).
    EXPECT_NEAR(90.0 - angle_deg(tr.field_ut, tr.gravity_g), 63.0, 0.01);
    EXPECT_NEAR(norm(tr.gravity_g), 1.0, 1e-5);
    // No distortion in the clean preset: what the sensor sees is the field itself.
    EXPECT_NEAR(norm(tr.mag_ut - tr.field_ut), 0.0, 1e-4);
  }
}

TEST(Physics, LevelBoardReadsGravityOnPlusZAndFieldNorthDown) {
  PhysicsConfig c = noiseless("clean");
  SimulatedBoard b(c, 1);
  b.hold(0.0f, 0.0f, 0.0f);
  b.truth(0);
  const BoardTruth tr = b.truth(30 * kS);
  ASSERT_EQ(tr.mode, MotionMode::holding);
  ahrs::app::SensorReading r{};
  ASSERT_TRUE(b.read(30 * kS, r));
  // A level board facing magnetic north: gravity +1 g on z, field (F cos I, 0, F sin I).
  EXPECT_EQ(r.acc[0], 0);
  EXPECT_EQ(r.acc[1], 0);
  EXPECT_EQ(r.acc[2], 8192);
  EXPECT_NEAR(r.mag[0] * c.mag.scale, 50.0 * std::cos(70.0 * M_PI / 180.0), 0.011);
  EXPECT_NEAR(r.mag[1] * c.mag.scale, 0.0, 0.011);
  EXPECT_NEAR(r.mag[2] * c.mag.scale, 50.0 * std::sin(70.0 * M_PI / 180.0), 0.011);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r.gyro[i], 0);
  EXPECT_EQ(r.temperature_centi, 2500);

  // Facing east (heading 90°, clockwise from north): north is on the board's left, -y.
  b.hold(90.0f, 0.0f, 0.0f);
  const BoardTruth east = b.truth(60 * kS);
  EXPECT_NEAR(east.heading_deg, 90.0, 1e-3);
  EXPECT_NEAR(east.field_ut.x, 0.0, 1e-3);
  EXPECT_NEAR(east.field_ut.y, -50.0 * std::cos(70.0 * M_PI / 180.0), 1e-3);
  // Nose up 10°: gravity moves to -x.
  b.hold(90.0f, 10.0f, 0.0f);
  const BoardTruth up = b.truth(90 * kS);
  EXPECT_NEAR(up.gravity_g.x, -std::sin(10.0 * M_PI / 180.0), 1e-5);
  // Right wing down 20°: gravity moves to +y.
  b.hold(90.0f, 0.0f, 20.0f);
  const BoardTruth right = b.truth(120 * kS);
  EXPECT_NEAR(right.gravity_g.y, std::sin(20.0 * M_PI / 180.0), 1e-5);
}

TEST(Physics, DistortionIsSoftIronTimesFieldPlusHardIron) {
  PhysicsConfig c = noiseless("rouv");
  SimulatedBoard b(c, 1);
  for (uint64_t t = 0; t < 20 * kS; t += 333 * kMs) {
    const BoardTruth tr = b.truth(t);
    const Vec3 f = tr.field_ut;
    const float (*k)[3] = c.distortion.k;
    const Vec3 expect{f.x + k[0][0] * f.x + c.distortion.bias_ut[0],
                      f.y + k[1][0] * f.x + k[1][1] * f.y + c.distortion.bias_ut[1],
                      f.z + k[2][0] * f.x + k[2][1] * f.y + k[2][2] * f.z + c.distortion.bias_ut[2]};
    EXPECT_NEAR(norm(tr.mag_ut - expect), 0.0, 1e-3);
    ahrs::app::SensorReading r{};
    ASSERT_TRUE(b.read(t, r));
    // What other instruments see is the truth of that last reading.
    EXPECT_EQ(b.last_truth().t_us, t);
    EXPECT_EQ(b.last_truth().mag_ut.x, tr.mag_ut.x);
    EXPECT_EQ(b.last_truth().mount.heading, tr.mount.heading);
    // Counts are the value rounded at the stated sensitivity: within half a count.
    EXPECT_NEAR(r.mag[0] * c.mag.scale, tr.mag_ut.x, 0.5 * c.mag.scale + 1e-4);
    EXPECT_NEAR(r.mag[1] * c.mag.scale, tr.mag_ut.y, 0.5 * c.mag.scale + 1e-4);
    EXPECT_NEAR(r.mag[2] * c.mag.scale, tr.mag_ut.z, 0.5 * c.mag.scale + 1e-4);
  }
}

TEST(Physics, CountsSaturateAtTheStatedRange) {
  const AxisModel mag{0.01f, 200.0f, 0.0f};
  EXPECT_EQ(to_counts(0.004f, mag), 0);
  EXPECT_EQ(to_counts(0.006f, mag), 1);
  EXPECT_EQ(to_counts(-0.006f, mag), -1);
  EXPECT_EQ(to_counts(199.99f, mag), 19999);
  EXPECT_EQ(to_counts(200.0f, mag), 20000);
  EXPECT_EQ(to_counts(350.0f, mag), 20000);
  EXPECT_EQ(to_counts(-1e30f, mag), -20000);
  EXPECT_EQ(to_counts(NAN, mag), 0);
  // ±4 g at 8192 counts/g would be ±32768: the int16 range clips it at ±32767.
  const AxisModel acc{1.0f / 8192.0f, 4.0f, 0.0f};
  EXPECT_EQ(to_counts(4.5f, acc), 32767);
  EXPECT_EQ(to_counts(-4.5f, acc), -32767);

  // A field beyond the clean preset's ±200 µT range saturates the magnetometer.
  PhysicsConfig c = noiseless("clean");
  c.field.strength_ut = 900.0f;
  ASSERT_EQ(validate(c), ConfigError::ok);
  SimulatedBoard b(c, 1);
  b.hold(0.0f, 0.0f, 0.0f);
  ahrs::app::SensorReading r{};
  ASSERT_TRUE(b.read(20 * kS, r));
  EXPECT_EQ(r.mag[0], 20000);  // 900·cos 70° = 308 µT
  EXPECT_EQ(r.mag[1], 0);
  EXPECT_EQ(r.mag[2], 20000);  // 846 µT
}

// Integrating the gyro's body rates must reproduce the attitude the accelerometer and the truth
// report: C_bn' = -[ω×]·C_bn.
TEST(Physics, GyroIntegratesToTheAttitude) {
  for (float envelope : {180.0f, 30.0f}) {
    PhysicsConfig c = noiseless("paper");
    c.manoeuvre.envelope_deg = envelope;
    c.mount_yaw_deg = 7.0f;
    SimulatedBoard b(c, 1);
    const uint64_t t0 = 5 * kS, dt_us = 200;
    const BoardTruth start = b.truth(t0);
    Mat3 cm = dcm_from_euler(start.board);
    for (uint64_t t = t0; t < t0 + 4 * kS; t += dt_us) {
      // Midpoint rate over the step, then the exact rotation for that rate.
      const BoardTruth mid = b.truth(t + dt_us / 2);
      const double dt = dt_us * 1e-6;
      const double wx = mid.rate_dps.x * M_PI / 180 * dt, wy = mid.rate_dps.y * M_PI / 180 * dt,
                   wz = mid.rate_dps.z * M_PI / 180 * dt;
      const double th = std::sqrt(wx * wx + wy * wy + wz * wz);
      const double s = th > 0 ? std::sin(th) / th : 1.0, k = th > 0 ? (1 - std::cos(th)) / (th * th) : 0.5;
      // R = exp(-[w×]) = I - s[w×] + k[w×]²
      const double W[3][3] = {{0, -wz, wy}, {wz, 0, -wx}, {-wy, wx, 0}};
      double R[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          double w2 = 0;
          for (int m = 0; m < 3; ++m) w2 += W[i][m] * W[m][j];
          R[i][j] = (i == j ? 1.0 : 0.0) - s * W[i][j] + k * w2;
        }
      Mat3 next{};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          next.m[i][j] = float(R[i][0] * cm.m[0][j] + R[i][1] * cm.m[1][j] + R[i][2] * cm.m[2][j]);
      cm = next;
    }
    const BoardTruth end = b.truth(t0 + 4 * kS);
    const Mat3 ct = dcm_from_euler(end.board);
    // Compare the body axes: each within 0.2° after 4 s of integration.
    for (int i = 0; i < 3; ++i) {
      const Vec3 a{cm.m[i][0], cm.m[i][1], cm.m[i][2]}, e{ct.m[i][0], ct.m[i][1], ct.m[i][2]};
      EXPECT_LT(angle_deg(a, e), 0.2) << "envelope " << envelope << " axis " << i;
    }
    // And the accelerometer's gravity is the third column of the same matrix.
    EXPECT_NEAR(end.gravity_g.x, ct.m[0][2], 1e-4);
    EXPECT_NEAR(end.gravity_g.y, ct.m[1][2], 1e-4);
    EXPECT_NEAR(end.gravity_g.z, ct.m[2][2], 1e-4);
  }
}

TEST(Physics, TruthHeadingIsTheTiltCompensatedHeading) {
  PhysicsConfig c = noiseless("clean");
  c.field.declination_deg = -3.5f;
  SimulatedBoard b(c, 1);
  int checked = 0;
  for (uint64_t t = 0; t < 41 * kS; t += 97 * kMs) {
    const BoardTruth tr = b.truth(t);
    if (std::fabs(tr.board.pitch) > 80.0f * kRadPerDeg) continue;  // heading ill-defined
    const double h = tilt_compensated_heading(tr.field_ut, tr.gravity_g) * kDegPerRad;
    EXPECT_NEAR(wrap180(h - tr.heading_deg), 0.0, 0.05) << "t " << t;
    EXPECT_NEAR(wrap180(tr.true_heading_deg - tr.heading_deg + 3.5), 0.0, 1e-3);
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(Physics, MountYawAddsToTheBoardHeading) {
  PhysicsConfig c = noiseless("clean");
  c.mount_yaw_deg = 2.0f;
  SimulatedBoard b(c, 1);
  const float headings[] = {350, 35, 80, 125, 170, 215, 260, 305};
  uint64_t t = 0;
  for (float h : headings) {
    b.hold(h, 0.0f, 0.0f);
    b.truth(t);
    t += 20 * kS;
    const BoardTruth tr = b.truth(t);
    EXPECT_NEAR(wrap180(tr.mount.heading * kDegPerRad - h), 0.0, 1e-3);
    EXPECT_NEAR(wrap180(tr.heading_deg - (h + 2.0)), 0.0, 1e-3);
    const double hc = tilt_compensated_heading(tr.field_ut, tr.gravity_g) * kDegPerRad;
    EXPECT_NEAR(wrap180(hc - (h + 2.0)), 0.0, 1e-3);
  }
}

TEST(Physics, PresetsAreAsDocumented) {
  const PhysicsConfig clean = preset("clean");
  const PhysicsConfig paper = preset("paper");
  const PhysicsConfig rouv = preset("rouv");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(clean.distortion.bias_ut[i], 0.0f);
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(clean.distortion.k[i][j], 0.0f);
      EXPECT_FLOAT_EQ(paper.distortion.k[i][j], i == j ? 0.2f : 0.0f);
      if (j > i) {
        EXPECT_EQ(rouv.distortion.k[i][j], 0.0f);
      }
    }
    EXPECT_FLOAT_EQ(paper.distortion.bias_ut[i], 25.0f);
    EXPECT_GE(rouv.distortion.k[i][i], 0.15f);
    EXPECT_LE(rouv.distortion.k[i][i], 0.30f);
  }
  EXPECT_LE(std::fabs(rouv.distortion.k[1][0]), 0.05f);
  EXPECT_LE(std::fabs(rouv.distortion.k[2][0]), 0.05f);
  EXPECT_LE(std::fabs(rouv.distortion.k[2][1]), 0.05f);
  const float* hb = rouv.distortion.bias_ut;
  const double hard = std::sqrt(hb[0] * hb[0] + hb[1] * hb[1] + hb[2] * hb[2]);
  EXPECT_GT(hard / 50.0, 2.4);
  EXPECT_LT(hard / 50.0, 2.9);
  EXPECT_FLOAT_EQ(paper.mag.sigma, 0.024f * 50.0f);
  EXPECT_FLOAT_EQ(rouv.mag.sigma, 0.016f * 50.0f);
  EXPECT_LT(clean.mag.sigma, 0.005f * 50.0f);
  EXPECT_EQ(rouv.mag.full_scale, 400.0f);
  EXPECT_EQ(paper.manoeuvre.envelope_deg, 180.0f);

  // Noise and the paper's hard iron scale with the field strength.
  PhysicsConfig weak{};
  ASSERT_EQ(physics_preset("paper", EarthField{20.0f, 60.0f, 0.0f}, weak), ConfigError::ok);
  EXPECT_FLOAT_EQ(weak.distortion.bias_ut[0], 10.0f);
  EXPECT_FLOAT_EQ(weak.mag.sigma, 0.48f);

  PhysicsConfig out{};
  EXPECT_EQ(physics_preset("tumble", EarthField{}, out), ConfigError::unknown_preset);
  EXPECT_EQ(physics_preset("paper", EarthField{0.0f, 70.0f, 0.0f}, out),
            ConfigError::field_strength);
  EXPECT_EQ(physics_preset("paper", EarthField{50.0f, 95.0f, 0.0f}, out),
            ConfigError::inclination);

  SimulatedBoard b(rouv, 3);
  EXPECT_STREQ(b.info().model, "emu-rouv");
  EXPECT_EQ(b.info().mag_full_scale, 400.0f);
  EXPECT_EQ(b.info().mag_scale, 0.015f);
}

TEST(Physics, ValidateNamesTheBadField) {
  const PhysicsConfig good = preset("rouv");
  PhysicsConfig c = good;
  c.distortion.k[0][1] = 0.1f;
  EXPECT_EQ(validate(c), ConfigError::distortion);
  c = good;
  c.distortion.k[1][1] = -1.0f;
  EXPECT_EQ(validate(c), ConfigError::distortion);
  c = good;
  c.manoeuvre.envelope_deg = 0.0f;
  EXPECT_EQ(validate(c), ConfigError::envelope);
  c.manoeuvre.envelope_deg = 181.0f;
  EXPECT_EQ(validate(c), ConfigError::envelope);
  c = good;
  c.mount_yaw_deg = NAN;
  EXPECT_EQ(validate(c), ConfigError::mount_yaw);
  c = good;
  c.mag.scale = 0.001f;  // ±400 µT would need 400000 counts
  EXPECT_EQ(validate(c), ConfigError::mag_sensor);
  c = good;
  c.gyro.sigma = -1.0f;
  EXPECT_EQ(validate(c), ConfigError::gyro_sensor);
  c = good;
  c.manoeuvre.roll_period_s = 0.5f;
  EXPECT_EQ(validate(c), ConfigError::manoeuvre_period);
  EXPECT_STRNE(config_error_text(ConfigError::envelope), config_error_text(ConfigError::ok));
}

TEST(Physics, NoiseHasTheStatedSigmaAndIsDeterministic) {
  const PhysicsConfig c = preset("paper");
  SimulatedBoard a(c, 42), same(c, 42), other(c, 43);
  a.hold(30.0f, 0.0f, 0.0f);
  same.hold(30.0f, 0.0f, 0.0f);
  other.hold(30.0f, 0.0f, 0.0f);
  const BoardTruth tr = a.truth(20 * kS);
  same.truth(20 * kS);
  other.truth(20 * kS);
  const int n = 20000;
  double sum[3] = {}, sq[3] = {}, acc_sq = 0;
  int differ = 0;
  const float truth[3] = {tr.mag_ut.x, tr.mag_ut.y, tr.mag_ut.z};
  for (int i = 0; i < n; ++i) {
    const uint64_t t = 20 * kS + uint64_t(i) * 10 * kMs;
    ahrs::app::SensorReading r{}, r2{}, r3{};
    ASSERT_TRUE(a.read(t, r));
    ASSERT_TRUE(same.read(t, r2));
    ASSERT_TRUE(other.read(t, r3));
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(r.mag[k], r2.mag[k]);
      ASSERT_EQ(r.acc[k], r2.acc[k]);
      ASSERT_EQ(r.gyro[k], r2.gyro[k]);
      differ += r.mag[k] != r3.mag[k];
      const double e = r.mag[k] * c.mag.scale - truth[k];
      sum[k] += e;
      sq[k] += e * e;
    }
    const double ea = r.acc[2] * c.acc.scale - 1.0;
    acc_sq += ea * ea;
  }
  EXPECT_GT(differ, n);  // another seed gives other noise
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / n, sd = std::sqrt(sq[k] / n - mean * mean);
    EXPECT_NEAR(sd / c.mag.sigma, 1.0, 0.03) << "axis " << k;
    EXPECT_LT(std::fabs(mean), 4.0 * c.mag.sigma / std::sqrt(double(n))) << "axis " << k;
  }
  EXPECT_NEAR(std::sqrt(acc_sq / n) / c.acc.sigma, 1.0, 0.05);
}

// Fibonacci-sphere directions, nearly uniform.
std::vector<Vec3> sphere_grid(int n) {
  std::vector<Vec3> g;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), ph = i * 2.399963229728653;
    g.push_back(Vec3{float(r * std::cos(ph)), float(r * std::sin(ph)), float(z)});
  }
  return g;
}

TEST(Physics, FullSphereManoeuvreCoversEveryFieldDirectionIn41Seconds) {
  const PhysicsConfig c = noiseless("rouv");
  const std::vector<Vec3> grid = sphere_grid(1000);
  for (uint64_t start : {uint64_t(0), 17 * kS, 333 * kS, 86400 * kS}) {
    SimulatedBoard b(c, 1);
    std::vector<Vec3> dirs;
    for (int i = 0; i < 4096; ++i) {
      const Vec3 f = b.truth(start + uint64_t(i) * 10 * kMs).field_ut;
      dirs.push_back((1.0f / float(norm(f))) * f);
    }
    double worst = 0, mean = 0;
    for (const Vec3& g : grid) {
      float best = -2;
      for (const Vec3& d : dirs) best = std::fmax(best, dot(d, g));
      const double a = std::acos(std::fmin(1.0, double(best))) * 180.0 / M_PI;
      worst = std::fmax(worst, a);
      mean += a / grid.size();
    }
    EXPECT_LT(worst, 25.0) << "start " << start;
    EXPECT_LT(mean, 6.0) << "start " << start;
  }
}

TEST(Physics, EnvelopeLimitsPitchAndRollWhileHeadingTurns) {
  PhysicsConfig c = noiseless("rouv");
  c.manoeuvre.envelope_deg = 30.0f;
  SimulatedBoard b(c, 1);
  bool sector[12] = {};
  double max_tilt = 0, max_rate = 0;
  for (uint64_t t = 0; t < 41 * kS; t += 10 * kMs) {
    const BoardTruth tr = b.truth(t);
    EXPECT_LE(std::fabs(tr.board.pitch) * kDegPerRad, 30.0 + 1e-3);
    EXPECT_LE(std::fabs(tr.board.roll) * kDegPerRad, 30.0 + 1e-3);
    sector[int(tr.heading_deg / 30.0f) % 12] = true;
    max_tilt = std::fmax(max_tilt, angle_deg(tr.gravity_g, Vec3{0, 0, 1}));
    max_rate = std::fmax(max_rate, norm(tr.rate_dps));
  }
  for (bool s : sector) EXPECT_TRUE(s);
  EXPECT_GT(max_tilt, 25.0);  // the envelope is used, not just respected
  EXPECT_LT(max_rate, 100.0);
}

TEST(Physics, ManoeuvreIsSmoothAndItsRatesMatchItsAngles) {
  const ManoeuvreConfig m{};
  // Also days into a run: the phase is taken in integer microseconds.
  for (uint64_t base : {uint64_t(0), 1000000 * kS}) {
    for (uint64_t t = base; t < base + 30 * kS; t += 50 * kMs) {
      const Pose p = manoeuvre_pose(m, t), q = manoeuvre_pose(m, t + kMs);
      EXPECT_NEAR(wrap_pi(q.angle.heading - p.angle.heading), p.rate.heading * 1e-3f, 2e-5);
      EXPECT_NEAR(q.angle.pitch - p.angle.pitch, p.rate.pitch * 1e-3f, 2e-4);
      EXPECT_NEAR(wrap_pi(q.angle.roll - p.angle.roll), p.rate.roll * 1e-3f, 2e-5);
    }
  }
}

}  // namespace
