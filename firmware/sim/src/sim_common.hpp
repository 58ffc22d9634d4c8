// What the two generators (mag_sim.cpp, vehicle_sim.cpp) share: the check of the sensor part of
// their settings, the distortion D = scale·(I + K)·X̂ + bias, and how a run starts. One copy, so
// the generators cannot drift apart in what they accept or how they distort.
#pragma once
#include <cstdint>

#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/status.hpp"
#include "ahrs/sim/mag_sim.hpp"

namespace ahrs::sim::detail {

inline constexpr double kPi = 3.14159265358979323846;

inline bool finite(double v) { return v == v && v - v == 0.0; }

// The sensor settings both generators take (mag_sim.hpp's validate() says what is refused).
inline core::Status validate_sensor(const Distortion& d, double noise_sigma, uint32_t samples) {
  for (int i = 0; i < 3; ++i) {
    if (!finite(d.bias[i])) return core::Status::invalid_settings;
    for (int j = 0; j < 3; ++j) {
      if (!finite(d.K[i][j])) return core::Status::invalid_settings;
      if (j > i && d.K[i][j] != 0.0) return core::Status::invalid_settings;
    }
    if (!(1.0 + d.K[i][i] > 0.0)) return core::Status::invalid_settings;
  }
  if (!finite(d.scale) || !(d.scale > 0.0)) return core::Status::invalid_settings;
  if (!finite(noise_sigma) || noise_sigma < 0.0) return core::Status::invalid_settings;
  if (samples < 1 || samples > kMaxSimSamples) return core::Status::invalid_settings;
  return core::Status::ok;
}

// D = scale·(I + K)·x + bias, noise-free, K lower-triangular.
inline void distort(const Distortion& d, const double x[3], double out[3]) {
  for (int i = 0; i < 3; ++i) {
    double row = x[i];
    for (int j = 0; j <= i; ++j) row = row + d.K[i][j] * x[j];
    out[i] = d.scale * row + d.bias[i];
  }
}

// A generator's start(): stopped unless `valid` (its settings' validate()) is ok; then the
// settings kept and the PRNG seeded on the generator's own stream, nothing produced yet.
template <class Settings>
core::Status start_run(core::Status valid, const Settings& s, uint64_t stream, Settings& kept,
                       core::Pcg32& rng, uint32_t& produced, bool& running) {
  running = false;
  if (valid != core::Status::ok) return valid;
  kept = s;
  rng = core::Pcg32(s.seed, stream);
  produced = 0;
  running = true;
  return core::Status::ok;
}

}  // namespace ahrs::sim::detail
