#include "ahrs/sim/vehicle_sim.hpp"

#include <math.h>

#include "sim_common.hpp"

namespace ahrs::sim {
namespace {

// Distinct from mag_sim's stream, so both generators seeded alike draw different numbers.
constexpr uint64_t kStream = 0x7e41c1e5a3d0b1f9ULL;
using detail::finite;
using detail::kPi;
constexpr double kRad = kPi / 180.0;

// v (NED) in body axes: Rᵀ·v, R = Rz(ψ)·Ry(θ)·Rx(φ).
void ned_to_body(const Attitude& a, const double v[3], double out[3]) {
  const double cy = cos(a.heading), sy = sin(a.heading), cp = cos(a.pitch), sp = sin(a.pitch),
               cr = cos(a.roll), sr = sin(a.roll);
  const double r[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                          {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                          {-sp, cp * sr, cp * cr}};
  for (int i = 0; i < 3; ++i) out[i] = r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2];
}

}  // namespace

VehicleSettings vehicle_preset(double envelope_deg, uint64_t seed) {
  VehicleSettings s{};
  s.envelope_deg = envelope_deg;
  s.inclination_deg = 70.0;
  s.distortion = preset_paper().distortion;
  const double field = 50.0;
  s.distortion.scale = field;
  for (double& b : s.distortion.bias) b *= field;
  s.noise_sigma = preset_paper().noise_sigma * field;
  s.accel_sigma = 0.003;
  s.samples = 4096;
  s.seed = seed;
  return s;
}

core::Status validate(const VehicleSettings& s) {
  if (!finite(s.envelope_deg) || s.envelope_deg < 0.0 || s.envelope_deg > 180.0)
    return core::Status::invalid_settings;
  if (!finite(s.inclination_deg) || s.inclination_deg < -90.0 || s.inclination_deg > 90.0)
    return core::Status::invalid_settings;
  if (!finite(s.accel_sigma) || s.accel_sigma < 0.0) return core::Status::invalid_settings;
  return detail::validate_sensor(s.distortion, s.noise_sigma, s.samples);
}

core::Status VehicleSim::start(const VehicleSettings& s) {
  return detail::start_run(validate(s), s, kStream, settings_, rng_, produced_, running_);
}

double VehicleSim::uniform() {
  const uint64_t hi = rng_.next() >> 6, lo = rng_.next() >> 6;  // 26 + 26 bits
  return static_cast<double>((hi << 26) | lo) * 0x1.0p-52;
}

double VehicleSim::gaussian() {
  const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
  const double u2 = uniform();
  return sqrt(-2.0 * log(u1)) * cos(2.0 * kPi * u2);
}

bool VehicleSim::next(VehicleSample& out) {
  if (!running_ || produced_ >= settings_.samples) return false;
  Attitude a{};
  a.heading = 2.0 * kPi * uniform();
  if (settings_.envelope_deg >= 90.0) {
    a.pitch = asin(2.0 * uniform() - 1.0);
    a.roll = 2.0 * kPi * uniform() - kPi;
  } else {
    const double env = settings_.envelope_deg * kRad;
    a.pitch = env * (2.0 * uniform() - 1.0);
    a.roll = env * (2.0 * uniform() - 1.0);
  }
  double gravity[3];
  reading(settings_, a, out.mag, gravity);
  for (int i = 0; i < 3; ++i) {
    out.mag[i] += settings_.noise_sigma * gaussian();
    out.acc[i] = gravity[i] + settings_.accel_sigma * gaussian();
  }
  out.attitude = a;
  ++produced_;
  return true;
}

void reading(const VehicleSettings& s, const Attitude& a, double mag[3], double gravity[3]) {
  const double inc = s.inclination_deg * kRad;
  const double field_ned[3] = {cos(inc), 0.0, sin(inc)};
  const double down[3] = {0.0, 0.0, 1.0};
  double x[3];
  ned_to_body(a, field_ned, x);
  ned_to_body(a, down, gravity);
  detail::distort(s.distortion, x, mag);
}

double heading_of(const double b[3], double pitch, double roll) {
  const double xh = b[0] * cos(pitch) + b[1] * sin(pitch) * sin(roll) + b[2] * sin(pitch) * cos(roll);
  const double yh = b[1] * cos(roll) - b[2] * sin(roll);
  return atan2(-yh, xh);
}

double heading_error(double reference, double measured) {
  double e = remainder(reference - measured, 2.0 * kPi);
  if (e <= -kPi) e += 2.0 * kPi;
  return e;
}

}  // namespace ahrs::sim
