#include "ahrs/physics/config.hpp"

#include <math.h>
#include <string.h>

namespace ahrs::physics {
namespace {

// Two range settings of one magnetometer, as real parts offer (e.g. ±2 and ±4 gauss).
constexpr AxisModel kMag200{0.01f, 200.0f, 0.0f};   // 0.01 µT/count, ±200 µT = ±20000 counts
constexpr AxisModel kMag400{0.015f, 400.0f, 0.0f};  // 0.015 µT/count, ±400 µT ≈ ±26667 counts
constexpr AxisModel kAcc{1.0f / 8192.0f, 4.0f, 0.0f};  // ±4 g = ±32768 counts
constexpr AxisModel kGyro{1.0f / 64.0f, 500.0f, 0.0f}; // ±500 °/s = ±32000 counts

bool finite3(const float* v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

bool axis_ok(const AxisModel& a) {
  return isfinite(a.scale) && isfinite(a.full_scale) && isfinite(a.sigma) && a.scale > 0.0f &&
         a.full_scale > 0.0f && a.sigma >= 0.0f && a.full_scale / a.scale <= 32768.0f;
}

bool in(float v, float lo, float hi) { return isfinite(v) && v >= lo && v <= hi; }

}  // namespace

const char* config_error_text(ConfigError e) {
  switch (e) {
    case ConfigError::ok: return "ok";
    case ConfigError::unknown_preset: return "unknown preset (expected clean, paper or rouv)";
    case ConfigError::field_strength: return "field strength must be in (0, 1000] uT";
    case ConfigError::inclination: return "inclination must be in [-90, 90] degrees";
    case ConfigError::declination: return "declination must be in [-180, 180] degrees";
    case ConfigError::distortion:
      return "distortion K must be finite, lower-triangular, with 1 + k_ii > 0";
    case ConfigError::mag_sensor: return "magnetometer scale, full scale or noise invalid";
    case ConfigError::acc_sensor: return "accelerometer scale, full scale or noise invalid";
    case ConfigError::gyro_sensor: return "gyro scale, full scale or noise invalid";
    case ConfigError::envelope: return "envelope must be in (0, 180] degrees";
    case ConfigError::manoeuvre_period: return "manoeuvre periods must be in [1, 3600] s";
    case ConfigError::mount_yaw: return "mount yaw must be in [-180, 180] degrees";
    case ConfigError::turntable: return "turntable rate, settle amplitude or timing invalid";
    case ConfigError::temperature: return "temperature must be in [-40, 85] degrees C";
  }
  return "unknown configuration error";
}

ConfigError physics_preset(const char* name, const EarthField& field, PhysicsConfig& out) {
  PhysicsConfig c{};
  c.field = field;
  const float f = field.strength_ut;
  c.acc = kAcc;
  c.gyro = kGyro;
  if (strcmp(name, "clean") == 0) {
    // No distortion, low noise: the reference for conventions and heading tests.
    c.distortion = Distortion{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {0, 0, 0}};
    c.mag = kMag200;
    c.mag.sigma = 0.002f * f;
    c.acc.sigma = 0.0005f;
    c.gyro.sigma = 0.005f;
  } else if (strcmp(name, "paper") == 0) {
    // Section 5 of the paper: K = 0.2·I, ΔX = 0.5 and σ = 0.024, all in units of the field.
    c.distortion = Distortion{{{0.2f, 0, 0}, {0, 0.2f, 0}, {0, 0, 0.2f}},
                              {0.5f * f, 0.5f * f, 0.5f * f}};
    c.mag = kMag200;
    c.mag.sigma = 0.024f * f;
    c.acc.sigma = 0.002f;
    c.gyro.sigma = 0.03f;
  } else if (strcmp(name, "rouv") == 0) {
    // A small underwater vehicle: hard iron about 2.7× the earth field (thrusters, battery),
    // strong soft iron with misalignment, and the paper's measured sensor noise σ = 0.016.
    c.distortion = Distortion{{{0.22f, 0, 0}, {0.05f, 0.15f, 0}, {-0.03f, 0.04f, 0.30f}},
                              {-125.0f, 30.0f, -40.0f}};
    c.mag = kMag400;
    c.mag.sigma = 0.016f * f;
    c.acc.sigma = 0.002f;
    c.gyro.sigma = 0.03f;
  } else {
    return ConfigError::unknown_preset;
  }
  strncpy(c.preset, name, sizeof c.preset - 1);
  c.preset[sizeof c.preset - 1] = '\0';
  out = c;
  return validate(out);
}

ConfigError validate(const PhysicsConfig& c) {
  if (!in(c.field.strength_ut, 1e-3f, 1000.0f)) return ConfigError::field_strength;
  if (!in(c.field.inclination_deg, -90.0f, 90.0f)) return ConfigError::inclination;
  if (!in(c.field.declination_deg, -180.0f, 180.0f)) return ConfigError::declination;
  const Distortion& d = c.distortion;
  for (int i = 0; i < 3; ++i) {
    if (!finite3(d.k[i])) return ConfigError::distortion;
    for (int j = i + 1; j < 3; ++j)
      if (d.k[i][j] != 0.0f) return ConfigError::distortion;
    if (!(1.0f + d.k[i][i] > 0.0f)) return ConfigError::distortion;
  }
  if (!finite3(d.bias_ut)) return ConfigError::distortion;
  if (!axis_ok(c.mag)) return ConfigError::mag_sensor;
  if (!axis_ok(c.acc)) return ConfigError::acc_sensor;
  if (!axis_ok(c.gyro)) return ConfigError::gyro_sensor;
  const ManoeuvreConfig& m = c.manoeuvre;
  if (!(isfinite(m.envelope_deg) && m.envelope_deg > 0.0f && m.envelope_deg <= 180.0f))
    return ConfigError::envelope;
  if (!in(m.yaw_period_s, 1.0f, 3600.0f) || !in(m.pitch_period_s, 1.0f, 3600.0f) ||
      !in(m.roll_period_s, 1.0f, 3600.0f))
    return ConfigError::manoeuvre_period;
  if (!in(c.mount_yaw_deg, -180.0f, 180.0f)) return ConfigError::mount_yaw;
  const TurntableConfig& t = c.turntable;
  if (!in(t.max_rate_dps, 0.1f, 360.0f) || !in(t.settle_amplitude_deg, 0.0f, 5.0f) ||
      !in(t.settle_tau_s, 0.01f, 10.0f) || !in(t.settle_frequency_hz, 0.0f, 20.0f))
    return ConfigError::turntable;
  if (!in(c.temperature_c, -40.0f, 85.0f)) return ConfigError::temperature;
  return ConfigError::ok;
}

}  // namespace ahrs::physics
