// The paper's magnetometer generator (section 5), generalised:
//   u uniform in (-π/2, π/2), v uniform in (-π, π),
//   X̂ = (cos u cos v, sin u, cos u sin v),
//   D = scale·(I + K)·X̂ + bias + δ,   δ Gaussian with standard deviation noise_sigma per axis,
// where K is the lower-triangular soft-iron distortion and bias the hard iron, both describing
// how the sensor distorts (the correction the calibration must find is derived in
// daemon/hostcal/truth.hpp). The paper's preset is K = 0.2·I, bias = 0.5·(1,1,1), σ = 0.024,
// scale 1, 4096 samples.
//
// Random numbers come from the core's Pcg32 and an own Box-Muller transform, never from std::
// distributions, whose output differs between standard libraries; the same seed and settings
// give the same samples on every platform with an IEEE libm (cos, sin, log, sqrt and round are
// the only libm calls). Samples are produced one at a time, so no buffer is needed.
#pragma once
#include <cstdint>

#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::sim {

inline constexpr uint32_t kMaxSimSamples = 10000000;

// How the sensor distorts the unit field X̂: D = scale·(I + K)·X̂ + bias.
struct Distortion {
  double K[3][3];   // lower-triangular: entries above the diagonal must be zero
  double bias[3];   // output units
  double scale;     // field strength in output units (1 for normalised data, ~48 for µT)
};

struct SimSettings {
  Distortion distortion;
  double noise_sigma;  // output units
  uint32_t samples;
  uint64_t seed;
  bool integer;  // round every value to the nearest integer, as a sensor's raw counts are
};

// Section 5 of the paper: K = 0.2·I, bias 0.5·(1,1,1), σ = 0.024, scale 1, 4096 samples, seed 1.
SimSettings preset_paper();

// invalid_settings when a value is not finite, K has an entry above the diagonal, a diagonal
// element of I + K is not positive (an axis reversed or flattened), scale is not positive,
// noise_sigma is negative or samples is outside 1..kMaxSimSamples.
[[nodiscard]] core::Status validate(const SimSettings& s);

class MagSim {
 public:
  [[nodiscard]] core::Status start(const SimSettings& s);

  // Writes the next sample to out and returns true, or returns false once all are produced
  // (or when start() did not succeed).
  bool next(double out[3]);

  [[nodiscard]] uint32_t produced() const { return produced_; }

 private:
  double uniform_open();  // uniform in (0, 1), on a 2^-52 grid
  double gaussian();      // standard normal, Box-Muller

  SimSettings settings_{};
  core::Pcg32 rng_{0, 0};
  uint32_t produced_ = 0;
  bool running_ = false;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace ahrs::sim
