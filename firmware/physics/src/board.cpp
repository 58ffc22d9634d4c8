#include "ahrs/physics/board.hpp"

#include <math.h>
#include <string.h>

namespace ahrs::physics {
namespace {

// Independent PCG32 streams of one seed, one per sensor.
constexpr uint64_t kMagStream = 0x6d6167;   // "mag"
constexpr uint64_t kAccStream = 0x616363;   // "acc"
constexpr uint64_t kGyroStream = 0x677972;  // "gyr"

}  // namespace

int16_t to_counts(float value, const AxisModel& axis) {
  float limit = floorf(axis.full_scale / axis.scale);
  if (limit > 32767.0f) limit = 32767.0f;
  const float c = floorf(value / axis.scale + 0.5f);
  // Compared before the conversion so that no out-of-range (or NaN) float reaches the cast.
  if (!(c < limit)) return static_cast<int16_t>(c != c ? 0.0f : limit);
  if (!(c > -limit)) return static_cast<int16_t>(-limit);
  return static_cast<int16_t>(c);
}

SimulatedBoard::SimulatedBoard(const PhysicsConfig& cfg, uint64_t seed)
    : cfg_(cfg),
      motion_(cfg.manoeuvre, cfg.turntable),
      mag_noise_(seed, kMagStream),
      acc_noise_(seed, kAccStream),
      gyro_noise_(seed, kGyroStream) {
  const float inc = cfg.field.inclination_deg * kRadPerDeg;
  field_ned_ = cfg.field.strength_ut * Vec3{cosf(inc), 0.0f, sinf(inc)};
  soft_ = identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) soft_.m[i][j] += cfg.distortion.k[i][j];
  mount_ = rot_z(cfg.mount_yaw_deg * kRadPerDeg);
}

ahrs::app::SensorInfo SimulatedBoard::info() const {
  ahrs::app::SensorInfo s{};
  strncpy(s.model, "emu-", sizeof s.model - 1);
  strncat(s.model, cfg_.preset, sizeof s.model - 1 - strlen(s.model));
  s.mag_scale = cfg_.mag.scale;
  s.acc_scale = cfg_.acc.scale;
  s.gyro_scale = cfg_.gyro.scale;
  s.mag_full_scale = cfg_.mag.full_scale;
  s.acc_full_scale = cfg_.acc.full_scale;
  s.gyro_full_scale = cfg_.gyro.full_scale;
  return s;
}

BoardTruth SimulatedBoard::truth(uint64_t now_us) {
  const Pose p = motion_.pose(now_us);
  const Mat3 c_bn = mount_ * dcm_from_euler(p.angle);
  BoardTruth t{};
  t.t_us = now_us;
  t.mount = p.angle;
  t.board = euler_from_dcm(c_bn);
  t.heading_deg = wrap_360(t.board.heading * kDegPerRad);
  t.true_heading_deg = wrap_360(t.heading_deg + cfg_.field.declination_deg);
  t.field_ut = c_bn * field_ned_;
  t.mag_ut = soft_ * t.field_ut + Vec3{cfg_.distortion.bias_ut[0], cfg_.distortion.bias_ut[1],
                                       cfg_.distortion.bias_ut[2]};
  t.gravity_g = Vec3{c_bn.m[0][2], c_bn.m[1][2], c_bn.m[2][2]};
  t.rate_dps = kDegPerRad * (mount_ * body_rate(p.angle, p.rate));
  t.mode = motion_.mode();
  return t;
}

bool SimulatedBoard::read(uint64_t now_us, ahrs::app::SensorReading& out) {
  const BoardTruth t = truth(now_us);
  last_ = t;
  const float m[3] = {t.mag_ut.x, t.mag_ut.y, t.mag_ut.z};
  const float a[3] = {t.gravity_g.x, t.gravity_g.y, t.gravity_g.z};
  const float g[3] = {t.rate_dps.x, t.rate_dps.y, t.rate_dps.z};
  for (int i = 0; i < 3; ++i) out.mag[i] = to_counts(m[i] + cfg_.mag.sigma * mag_noise_.next(), cfg_.mag);
  for (int i = 0; i < 3; ++i) out.acc[i] = to_counts(a[i] + cfg_.acc.sigma * acc_noise_.next(), cfg_.acc);
  for (int i = 0; i < 3; ++i)
    out.gyro[i] = to_counts(g[i] + cfg_.gyro.sigma * gyro_noise_.next(), cfg_.gyro);
  out.temperature_centi = static_cast<int16_t>(floorf(cfg_.temperature_c * 100.0f + 0.5f));
  return true;
}

void SimulatedBoard::hold(float heading_deg, float pitch_deg, float roll_deg) {
  if (pitch_deg > 90.0f) pitch_deg = 90.0f;
  if (pitch_deg < -90.0f) pitch_deg = -90.0f;
  motion_.hold(Euler{wrap_pi(heading_deg * kRadPerDeg), pitch_deg * kRadPerDeg,
                     wrap_pi(roll_deg * kRadPerDeg)});
}

void SimulatedBoard::resume_manoeuvre() { motion_.resume(); }

}  // namespace ahrs::physics
