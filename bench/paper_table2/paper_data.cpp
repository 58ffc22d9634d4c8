#include "paper_data.hpp"

#include <cmath>
#include <numbers>

#include "ahrs/core/pcg32.hpp"

namespace ahrs::bench {
namespace {

// Uniform in (0, 1) from 52 random bits (never 0, so the logarithm below stays finite).
double uniform_open(core::Pcg32& rng) {
  const uint64_t hi = rng.next() >> 6, lo = rng.next() >> 6;  // 26 + 26 bits
  return (static_cast<double>((hi << 26) | lo) + 0.5) * 0x1.0p-52;
}

// Standard normal by Box-Muller (one value per pair of uniforms; simplicity over speed).
double gaussian(core::Pcg32& rng) {
  const double r = std::sqrt(-2.0 * std::log(uniform_open(rng)));
  return r * std::cos(2.0 * std::numbers::pi * uniform_open(rng));
}

}  // namespace

bool paper_dataset(uint64_t seed, uint32_t count, double unit, core::Dataset& data) {
  if (count > core::kDatasetCapacity || !(unit > 0.0)) return false;
  core::Pcg32 rng(seed, 0x7ab1e2ULL);
  constexpr double pi = std::numbers::pi;
  for (uint32_t i = 0; i < count; ++i) {
    const double u = -pi / 2 + pi * uniform_open(rng);
    const double v = -pi + 2 * pi * uniform_open(rng);
    const double xh[3] = {std::cos(u) * std::cos(v), std::sin(u), std::cos(u) * std::sin(v)};
    core::RawSample& s = data.samples[i];
    for (int j = 0; j < 3; ++j) {
      const double x = 1.2 * xh[j] + 0.5 + 0.024 * gaussian(rng);
      const double c = std::round(x / unit);
      if (!(std::abs(c) <= 32767.0)) return false;
      s.mag[j] = static_cast<int16_t>(c);
      s.acc[j] = 0;
    }
  }
  data.count = count;
  data.mag_scale = static_cast<float>(unit);
  data.acc_scale = 0.0f;
  return true;
}

}  // namespace ahrs::bench
