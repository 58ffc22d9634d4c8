// Simulated magnetometer samples with a known correction, for the estimator tests: unit field
// directions x̂, measured n = A⁻¹(x̂ + b) + δ so that the true correction A·n - b (A = I - K)
// recovers x̂ up to the noise δ. Seeded with the core's Pcg32 so every run sees the same data.
#pragma once
#include <cstdint>
#include <vector>

#include "ahrs/core/pcg32.hpp"
#include "ahrs/estimators/estimators.hpp"

namespace ahrs::test {

using est::Genes9;
using est::Vec3d;

class Random {
 public:
  explicit Random(uint64_t seed) : pcg_(seed, 0x5eedULL) {}
  double uniform();                    // [0, 1) with 53 random bits
  double uniform(double a, double b);  // [a, b)
  double gaussian();                   // N(0, 1), Box-Muller

 private:
  core::Pcg32 pcg_;
};

struct Scenario {
  Genes9 truth{};       // the correction to recover
  std::size_t count = 2000;
  double noise = 0.0;   // σ of δ on each axis of the measurement
  double min_z = -1.0;  // x̂ restricted to min_z <= x̂_z <= max_z (partial coverage)
  double max_z = 1.0;
  uint64_t seed = 1;
};

// Directions uniform on the (part of the) sphere.
std::vector<Vec3d> simulate(const Scenario& s);

// The paper's section 5: u in (-π/2, π/2), v in (-π, π), X = 1.2·x̂ + 0.5 + δ, σ = 0.024, whose
// correction is K = I/6, ΔX = 5/12 (paper_truth()).
std::vector<Vec3d> paper_data(std::size_t count, uint64_t seed);
Genes9 paper_truth();

// A random lower-triangular correction: |k_ii| <= 0.3, |k_ij| <= 0.1, |Δx| <= 0.5.
Genes9 random_truth(uint64_t seed);

// Points on the hyperboloid -x0² + x1² + x2² = 1 (no ellipsoid fits them).
std::vector<Vec3d> hyperboloid(std::size_t count, uint64_t seed);

}  // namespace ahrs::test
