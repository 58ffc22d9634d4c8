// Scripted sensor readings for the firmware tests.
#pragma once
#include <cmath>
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "fakes.hpp"

namespace fw_test {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMagScale = 0.1;           // µT per count (ScriptedSensors::info)
constexpr double kAccCounts = 4096.0;       // counts per g
constexpr double kFieldUt = 50.0;
constexpr double kInclinationDeg = 70.0;

inline int16_t clamp16(double v) {
  const double r = std::lround(v);
  return static_cast<int16_t>(r > 32767 ? 32767 : r < -32768 ? -32768 : r);
}

// A still board at yaw/pitch/roll (degrees, Z-Y-X) in the earth field, no distortion: body
// vectors v_body = Rᵀ v_ned as in the heading test.
inline ahrs::app::SensorReading attitude_reading(double yaw_deg, double pitch_deg, double roll_deg) {
  const double y = yaw_deg * kPi / 180, p = pitch_deg * kPi / 180, r = roll_deg * kPi / 180;
  const double cy = std::cos(y), sy = std::sin(y), cp = std::cos(p), sp = std::sin(p);
  const double cr = std::cos(r), sr = std::sin(r);
  const double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  const double inc = kInclinationDeg * kPi / 180;
  const double m[3] = {kFieldUt * std::cos(inc), 0.0, kFieldUt * std::sin(inc)};
  ahrs::app::SensorReading out{};
  for (int i = 0; i < 3; ++i) {
    const double bm = R[0][i] * m[0] + R[1][i] * m[1] + R[2][i] * m[2];
    const double bg = R[2][i];  // gravity (0, 0, 1 g) in body axes
    out.mag[i] = clamp16(bm / kMagScale);
    out.acc[i] = clamp16(bg * kAccCounts);
  }
  out.temperature_centi = 2150;
  return out;
}

// Hard and soft iron as the paper's model: measured = (I + K)·x + ΔX (counts), K lower-triangular.
struct Distortion {
  double k[3][3] = {{0.10, 0, 0}, {0.02, -0.05, 0}, {-0.03, 0.04, 0.08}};
  double bias[3] = {60, -40, 25};
};

// The board turned through every direction: sample k (at 100 Hz) sees the field along the k-th
// point of a 4096-point Fibonacci sphere, distorted, with a small deterministic noise.
inline ahrs::app::SensorReading manoeuvre_reading(uint64_t t_us, const Distortion& d) {
  const uint64_t k = t_us / 10000;
  const double n = 4096.0;
  const double i = static_cast<double>(k % 4096);
  const double z = 1.0 - 2.0 * (i + 0.5) / n;
  const double rho = std::sqrt(1.0 - z * z);
  const double phi = i * kPi * (3.0 - std::sqrt(5.0));
  const double x[3] = {rho * std::cos(phi), rho * std::sin(phi), z};
  const double field = kFieldUt / kMagScale;  // 500 counts
  uint32_t h = static_cast<uint32_t>(k) * 2654435761u;
  ahrs::app::SensorReading out{};
  for (int a = 0; a < 3; ++a) {
    double v = x[a] * field + d.bias[a];
    for (int b = 0; b <= a; ++b) v += d.k[a][b] * x[b] * field;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    const double noise = (static_cast<double>(h % 1001) / 1000.0 - 0.5) * 4.0;  // ±2 counts
    out.mag[a] = clamp16(v + noise);
  }
  // Gravity at a constant 70° from the true field, as for a board turned in the Earth's field:
  // g = sin 70°·x + cos 70°·p, p a unit vector perpendicular to x (x × e, e the axis x is least
  // along).
  const int e = std::abs(x[0]) < std::abs(x[1]) ? (std::abs(x[0]) < std::abs(x[2]) ? 0 : 2)
                                                : (std::abs(x[1]) < std::abs(x[2]) ? 1 : 2);
  double p[3] = {0, 0, 0};
  p[(e + 1) % 3] = x[(e + 2) % 3];
  p[(e + 2) % 3] = -x[(e + 1) % 3];
  const double lp = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  const double sd = std::sin(70.0 * kPi / 180.0), cd = std::cos(70.0 * kPi / 180.0);
  for (int a = 0; a < 3; ++a) out.acc[a] = clamp16((sd * x[a] + cd * p[a] / lp) * kAccCounts);
  out.gyro[2] = static_cast<int16_t>(16 * 30);  // turning at 30 °/s
  out.temperature_centi = 2150;
  return out;
}

}  // namespace fw_test
