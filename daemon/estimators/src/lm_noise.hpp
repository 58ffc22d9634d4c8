// Shared by lm.cpp and lm_noise.cpp: the objective's inputs, and the noise terms of the
// noise-aware and noise-weighted fits (their derivation is in lm_noise.cpp).
#pragma once
#include <Eigen/Dense>
#include <cstdint>
#include <span>

#include "ahrs/estimators/estimators.hpp"

namespace ahrs::est::lm {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// The objective's inputs besides the genes.
struct Problem {
  std::span<const Vec3d> samples;
  std::span<const Vec3d> gravity;  // empty: magnitude term only
  double weight = 0;               // λ
  uint16_t mask = kAllGenes;
  double noise_var = 0;            // σ² of the noise-aware fit; 0: plain F
  bool correct_magnitude = true, correct_dip = true;
  bool weighted = false;           // the noise-weighted F_w instead
  double dip_scale = 1;            // F_w: 1 - ref²
  double ref = 0;                  // F_w: dip sums centred on it (no cancellation)
  bool extra() const { return noise_var > 0.0 || weighted; }
  bool dip() const { return weight > 0.0 && !gravity.empty(); }
};

inline bool has_direction(const Vec3d& g) { return g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0; }

// Q: minus the expected contribution of noise σ² = p.noise_var to F (both terms, or the one
// p.correct_* leave on).
double noise_correction(const Genes9& genes, const Problem& p);

// σ² from the magnitude residual at `genes`, p the number of fitted genes.
double estimate_noise_var(const Genes9& genes, std::span<const Vec3d> samples, std::size_t p);

// F_w, the noise-weighted objective.
double weighted_f(const Genes9& genes, const Problem& p);

// The Gauss-Newton matrix of F_w with its weights held at the genes' values: F's alone would
// make the descent crawl where the weights differ from 1 (measured: at ±15° and twice the paper's
// noise it succeeded on 5 of 40 seeds).
Mat9 weighted_hessian(const Genes9& genes, const Problem& p);

}  // namespace ahrs::est::lm
