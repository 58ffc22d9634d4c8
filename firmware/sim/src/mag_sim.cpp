#include "ahrs/sim/mag_sim.hpp"

#include <math.h>

namespace ahrs::sim {
namespace {

// The simulator's PRNG stream, distinct from the GA's, so a GA seeded like the simulator does
// not replay the same numbers.
constexpr uint64_t kStream = 0x5eed0f5a5e4d1a7bULL;
constexpr double kPi = 3.14159265358979323846;

bool finite(double v) { return v == v && v - v == 0.0; }

}  // namespace

SimSettings preset_paper() {
  SimSettings s{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s.distortion.K[i][j] = i == j ? 0.2 : 0.0;
    s.distortion.bias[i] = 0.5;
  }
  s.distortion.scale = 1.0;
  s.noise_sigma = 0.024;
  s.samples = 4096;
  s.seed = 1;
  s.integer = false;
  return s;
}

core::Status validate(const SimSettings& s) {
  const Distortion& d = s.distortion;
  for (int i = 0; i < 3; ++i) {
    if (!finite(d.bias[i])) return core::Status::invalid_settings;
    for (int j = 0; j < 3; ++j) {
      if (!finite(d.K[i][j])) return core::Status::invalid_settings;
      if (j > i && d.K[i][j] != 0.0) return core::Status::invalid_settings;
    }
    if (!(1.0 + d.K[i][i] > 0.0)) return core::Status::invalid_settings;
  }
  if (!finite(d.scale) || !(d.scale > 0.0)) return core::Status::invalid_settings;
  if (!finite(s.noise_sigma) || s.noise_sigma < 0.0) return core::Status::invalid_settings;
  if (s.samples < 1 || s.samples > kMaxSimSamples) return core::Status::invalid_settings;
  return core::Status::ok;
}

core::Status MagSim::start(const SimSettings& s) {
  running_ = false;
  const core::Status st = validate(s);
  if (st != core::Status::ok) return st;
  settings_ = s;
  rng_ = core::Pcg32(s.seed, kStream);
  produced_ = 0;
  has_spare_ = false;
  spare_ = 0.0;
  running_ = true;
  return core::Status::ok;
}

double MagSim::uniform_open() {
  // 52 random bits k; (k + 0.5)·2^-52 needs 53 bits, so it is exact and never 0 or 1.
  const uint64_t hi = rng_.next() >> 6;
  const uint64_t lo = rng_.next() >> 6;
  const uint64_t k = (hi << 26) | lo;
  return (static_cast<double>(k) + 0.5) * 0x1.0p-52;
}

double MagSim::gaussian() {
  // Box-Muller gives two independent normals per pair of uniforms; the second is kept for the
  // next call. u1 is never 0, so the logarithm is finite.
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform_open();
  const double u2 = uniform_open();
  const double r = sqrt(-2.0 * log(u1));
  const double theta = 2.0 * kPi * u2;
  spare_ = r * sin(theta);
  has_spare_ = true;
  return r * cos(theta);
}

bool MagSim::next(double out[3]) {
  if (!running_ || produced_ >= settings_.samples) return false;
  const double u = kPi * (uniform_open() - 0.5);        // (-π/2, π/2)
  const double v = 2.0 * kPi * (uniform_open() - 0.5);  // (-π, π)
  const double x[3] = {cos(u) * cos(v), sin(u), cos(u) * sin(v)};
  const Distortion& d = settings_.distortion;
  for (int i = 0; i < 3; ++i) {
    // (I + K)·X̂, row i, with K lower-triangular.
    double row = x[i];
    for (int j = 0; j <= i; ++j) row = row + d.K[i][j] * x[j];
    // The noise is drawn even when σ = 0, so noisy and noise-free runs of one seed share
    // their directions X̂.
    const double value = (d.scale * row + d.bias[i]) + settings_.noise_sigma * gaussian();
    out[i] = settings_.integer ? round(value) : value;
  }
  ++produced_;
  return true;
}

}  // namespace ahrs::sim
