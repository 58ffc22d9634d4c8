// Test data for the accelerometer term: a board that yaws freely but pitches and rolls only within
// ±envelope (a vehicle that cannot tumble), in a 50 µT field of 70° inclination, with soft and hard
// iron (the emulator's rouv kind of distortion) and the paper's measured noise (σ = 0.016 of the
// field). Also computes the heading error of a calibration on noise-free readings.
#pragma once
#include <cmath>
#include <memory>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/pcg32.hpp"
#include "paper_data.hpp"

namespace ahrs::test {

struct Attitude {
  double yaw, pitch, roll;  // radians, NED: yaw clockwise from north, z down
};

// v (NED) expressed in body axes: Rᵀ·v with R = Rz(yaw)·Ry(pitch)·Rx(roll).
inline void ned_to_body(const Attitude& a, const double v[3], double out[3]) {
  const double cy = std::cos(a.yaw), sy = std::sin(a.yaw), cp = std::cos(a.pitch),
               sp = std::sin(a.pitch), cr = std::cos(a.roll), sr = std::sin(a.roll);
  const double r[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  for (int i = 0; i < 3; ++i) {
    out[i] = 0;
    for (int j = 0; j < 3; ++j) out[i] += r[j][i] * v[j];
  }
}

struct TiltedBoard {
  double field = 50.0, inclination = 70.0 * 3.141592653589793 / 180.0;
  double kd[3][3] = {{0.2, 0, 0}, {0.03, 0.25, 0}, {-0.04, 0.05, 0.15}};
  double hard[3] = {-125, 30, -40};
  double mag_unit = 0.05;  // µT per count
  double acc_unit = 1.0 / 8192;

  // Magnetometer counts for an attitude (noise-free when rng is null).
  core::RawSample reading(const Attitude& a, core::Pcg32* rng) const {
    const double b_ned[3] = {field * std::cos(inclination), 0, field * std::sin(inclination)};
    const double up[3] = {0, 0, -1};  // a still accelerometer senses -g: 1 g upwards
    double b[3], f[3];
    ned_to_body(a, b_ned, b);
    ned_to_body(a, up, f);
    core::RawSample s{};
    for (int k = 0; k < 3; ++k) {
      double m = hard[k];
      for (int j = 0; j < 3; ++j) m += ((k == j) + kd[k][j]) * b[j];
      double acc = f[k];
      if (rng) {
        m += 0.016 * field * gaussian(*rng);
        acc += 0.003 * gaussian(*rng);
      }
      s.mag[k] = static_cast<int16_t>(std::lround(m / mag_unit));
      s.acc[k] = static_cast<int16_t>(std::lround(acc / acc_unit));
    }
    return s;
  }

  std::unique_ptr<core::Dataset> manoeuvre(double envelope_deg, uint64_t seed) const {
    auto d = std::make_unique<core::Dataset>();
    core::Pcg32 rng(seed, 31);
    const double env = envelope_deg * 3.141592653589793 / 180.0;
    d->count = core::kDatasetCapacity;
    d->mag_scale = static_cast<float>(mag_unit);
    d->acc_scale = static_cast<float>(acc_unit);
    for (uint32_t i = 0; i < d->count; ++i) {
      const Attitude a{rng.unit() * 6.283185307179586, rng.symmetric() * env,
                       rng.symmetric() * env};
      d->samples[i] = reading(a, &rng);
    }
    return d;
  }

  // Tilt-compensated heading error (degrees RMS) of a calibration over 36 headings, level and
  // tilted by ±envelope/2 in pitch and in roll, on noise-free readings.
  double heading_rms(const core::Genes& g, const core::Normalisation& n,
                     double envelope_deg) const {
    const double pi = 3.141592653589793;
    const core::Coeffs c = core::coeffs_of(g);
    const float inv = 1.0f / n.scale;
    const double half = envelope_deg * pi / 360.0;
    const double tilts[5][2] = {{0, 0}, {half, 0}, {-half, 0}, {0, half}, {0, -half}};
    double sq = 0;
    int count = 0;
    for (const auto& t : tilts) {
      for (int k = 0; k < 36; ++k) {
        const Attitude a{k * 10 * pi / 180, t[0], t[1]};
        const core::Vec3f x = core::corrected(c, core::normalised(n, inv, reading(a, nullptr)));
        const double xh = x.x * std::cos(a.pitch) + x.y * std::sin(a.roll) * std::sin(a.pitch) +
                          x.z * std::cos(a.roll) * std::sin(a.pitch);
        const double yh = x.y * std::cos(a.roll) - x.z * std::sin(a.roll);
        const double e = std::remainder(std::atan2(-yh, xh) - a.yaw, 2 * pi) * 180 / pi;
        sq += e * e;
        ++count;
      }
    }
    return std::sqrt(sq / count);
  }
};

}  // namespace ahrs::test
