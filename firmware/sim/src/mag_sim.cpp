#include "ahrs/sim/mag_sim.hpp"

#include <math.h>

#include "sim_common.hpp"

namespace ahrs::sim {
namespace {

// The simulator's PRNG stream, distinct from the GA's, so a GA seeded like the simulator does
// not replay the same numbers.
constexpr uint64_t kStream = 0x5eed0f5a5e4d1a7bULL;
using detail::kPi;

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
  return detail::validate_sensor(s.distortion, s.noise_sigma, s.samples);
}

core::Status MagSim::start(const SimSettings& s) {
  const core::Status st =
      detail::start_run(validate(s), s, kStream, settings_, rng_, produced_, running_);
  if (st != core::Status::ok) return st;
  has_spare_ = false;
  spare_ = 0.0;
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
  double clean[3];
  detail::distort(settings_.distortion, x, clean);
  for (int i = 0; i < 3; ++i) {
    // The noise is drawn even when σ = 0, so noisy and noise-free runs of one seed share
    // their directions X̂.
    const double value = clean[i] + settings_.noise_sigma * gaussian();
    out[i] = settings_.integer ? round(value) : value;
  }
  ++produced_;
  return true;
}

}  // namespace ahrs::sim
