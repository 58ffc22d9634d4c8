#include "simulate.hpp"

#include <cmath>
#include <numbers>

namespace ahrs::test {

double Random::uniform() {
  const uint64_t hi = pcg_.next() >> 5, lo = pcg_.next() >> 6;  // 27 + 26 bits
  return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
}

double Random::uniform(double a, double b) { return a + (b - a) * uniform(); }

double Random::gaussian() {
  const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::vector<Vec3d> simulate(const Scenario& s) {
  const Genes9& g = s.truth;
  // A = I - K, lower-triangular; n = A⁻¹(x̂ + b) by forward substitution.
  const double a00 = 1 - g[3], a10 = -g[4], a11 = 1 - g[5], a20 = -g[6], a21 = -g[7],
               a22 = 1 - g[8];
  Random rng(s.seed);
  std::vector<Vec3d> out;
  out.reserve(s.count);
  for (std::size_t i = 0; i < s.count; ++i) {
    const double z = rng.uniform(s.min_z, s.max_z);
    const double phi = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double t0 = r * std::cos(phi) + g[0], t1 = r * std::sin(phi) + g[1], t2 = z + g[2];
    const double n0 = t0 / a00;
    const double n1 = (t1 - a10 * n0) / a11;
    const double n2 = (t2 - a20 * n0 - a21 * n1) / a22;
    out.push_back({n0 + s.noise * rng.gaussian(), n1 + s.noise * rng.gaussian(),
                   n2 + s.noise * rng.gaussian()});
  }
  return out;
}

std::vector<Vec3d> paper_data(std::size_t count, uint64_t seed) {
  Random rng(seed);
  std::vector<Vec3d> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double u = rng.uniform(-std::numbers::pi / 2, std::numbers::pi / 2);
    const double v = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double x[3] = {std::cos(u) * std::cos(v), std::sin(u), std::cos(u) * std::sin(v)};
    Vec3d m;
    for (int j = 0; j < 3; ++j) m[j] = 1.2 * x[j] + 0.5 + 0.024 * rng.gaussian();
    out.push_back(m);
  }
  return out;
}

Genes9 paper_truth() {
  // X = 1.2·x̂ + 0.5  =>  x̂ = X - X/6 - 5/12.
  const double k = 1.0 / 6.0, b = 5.0 / 12.0;
  return Genes9{b, b, b, k, 0, k, 0, 0, k};
}

Genes9 random_truth(uint64_t seed) {
  Random rng(seed * 7919 + 17);
  Genes9 g;
  for (int i = 0; i < 3; ++i) g[i] = rng.uniform(-0.5, 0.5);
  g[3] = rng.uniform(-0.3, 0.3);
  g[4] = rng.uniform(-0.1, 0.1);
  g[5] = rng.uniform(-0.3, 0.3);
  g[6] = rng.uniform(-0.1, 0.1);
  g[7] = rng.uniform(-0.1, 0.1);
  g[8] = rng.uniform(-0.3, 0.3);
  return g;
}

std::vector<Vec3d> hyperboloid(std::size_t count, uint64_t seed) {
  Random rng(seed);
  std::vector<Vec3d> out;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = rng.uniform(-1.5, 1.5), phi = rng.uniform(-std::numbers::pi, std::numbers::pi);
    out.push_back({std::sinh(t), std::cosh(t) * std::cos(phi), std::cosh(t) * std::sin(phi)});
  }
  return out;
}

}  // namespace ahrs::test
