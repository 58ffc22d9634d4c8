// Deterministic Gaussian noise: the Box-Muller transform on the calibration core's PCG32, so the
// same seed gives the same noise on every run (std:: distributions differ between libraries).
// Each sensor owns one generator on its own PCG32 stream, so adding a gyro reading never shifts
// the magnetometer's noise sequence.
#pragma once
#include <cstdint>

#include "ahrs/core/pcg32.hpp"

namespace ahrs::physics {

class Gaussian {
 public:
  // stream selects an independent PCG32 sequence for the same seed.
  Gaussian(uint64_t seed, uint64_t stream) : rng_(seed, stream) {}

  // A standard normal deviate (mean 0, σ 1). Box-Muller yields two; the second is kept for the
  // next call.
  float next();

 private:
  ahrs::core::Pcg32 rng_;
  float spare_ = 0.0f;
  bool has_spare_ = false;
};

}  // namespace ahrs::physics
