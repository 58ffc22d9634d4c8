// Test data for the core: the paper's simulated dataset (section 5) generated with the core's own
// PRNG (the simulator tool lives in firmware/sim; the core's tests need only this much and must
// not depend on it). Distortion D = 1.2·X̂ + 0.5 + N(0, σ) quantised to counts of `unit`.
#pragma once
#include <cmath>
#include <memory>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/pcg32.hpp"

namespace ahrs::test {

struct PaperData {
  std::unique_ptr<core::Dataset> data = std::make_unique<core::Dataset>();
  double unit = 1e-4;   // input units per count
  double field = 1.0;   // field strength in input units
};

inline double gaussian(core::Pcg32& rng) {
  // Box-Muller on two uniforms in (0, 1].
  const double u1 = (static_cast<double>(rng.next()) + 1.0) / 4294967296.0;
  const double u2 = static_cast<double>(rng.next()) / 4294967296.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// field scales the whole distorted reading (raw-unit data: 48 µT, 2000 counts ...).
inline PaperData paper_data(uint64_t seed, uint32_t count = 4096, double sigma = 0.024,
                            double field = 1.0, double unit = 1e-4) {
  PaperData out;
  out.unit = unit;
  out.field = field;
  core::Pcg32 rng(seed, 77);
  core::Dataset& d = *out.data;
  d.count = count;
  d.mag_scale = static_cast<float>(unit);
  const double pi = 3.141592653589793;
  for (uint32_t i = 0; i < count; ++i) {
    const double u = (rng.unit() - 0.5) * pi;
    const double v = (rng.unit() * 2.0 - 1.0) * pi;
    const double x[3] = {std::cos(u) * std::cos(v), std::sin(u), std::cos(u) * std::sin(v)};
    for (int j = 0; j < 3; ++j) {
      const double reading = field * (1.2 * x[j] + 0.5 + sigma * gaussian(rng));
      d.samples[i].mag[j] = static_cast<int16_t>(std::lround(reading / unit));
    }
  }
  return out;
}

// The correction a perfect fit returns, in units of the field: K = I/6, ΔX = 5/12.
inline constexpr double kTruthGain = 1.0 / 6.0;
inline constexpr double kTruthBias = 5.0 / 12.0;

}  // namespace ahrs::test
