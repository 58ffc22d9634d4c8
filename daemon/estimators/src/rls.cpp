// The paper's RLS (section 1): the diagonal model corrected = (I - K)·n - ΔX fitted through its
// linearisation, then converted back.
//
// With d_i = 1 - k_ii and b_i = Δx_i, the unit-field condition
//   (d0·x0 - b0)² + (d1·x1 - b1)² + (d2·x2 - b2)² = 1
// divided by d2² is linear in six coefficients:
//   -2x0·a0 + x0²·a1 - 2x1·a2 + x1²·a3 - 2x2·a4 + a5 = -x2²,
//   a0 = b0·d0/d2², a1 = d0²/d2², a2 = b1·d1/d2², a3 = d1²/d2², a4 = b2/d2, a5 = (|b|² - 1)/d2².
// The division by d2² removes the overall scale from the linear model; it comes back from the
// unit-field condition itself. Inverting the definitions with the positive-diagonal convention:
//   d0 = d2·√a1,  d1 = d2·√a3,  b0 = d2·a0/√a1,  b1 = d2·a2/√a3,  b2 = d2·a4,
// and substituting b into a5·d2² = |b|² - 1:
//   d2² · (a0²/a1 + a2²/a3 + a4² - a5) = 1,  so  d2 = 1/√Q,  Q = a0²/a1 + a2²/a3 + a4² - a5.
// (Q is the right-hand side of the completed squares a1(x0 - a0/a1)² + a3(x1 - a2/a3)² +
// (x2 - a4)² = Q: a real ellipsoid needs a1 > 0, a3 > 0 and Q > 0.) Each failure of those is a
// division by zero or the root of a negative number and is reported as such, never as a NaN.
//
// Noise: the filter solves the linear model by least squares, but its regressors x0², x1² and its
// left-hand side -x2² carry the measurement noise too (errors in variables), which biases the
// estimate by O(σ²). On the paper's data (σ = 0.024) that is about +0.0023 on Δx2 and -0.0045 on
// k22 (mean over 40 seeds), a quarter of it at σ/2; lm has no such bias.
#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "common.hpp"

namespace ahrs::est {
namespace {

// Below this a coefficient used as a divisor is treated as zero: the quotient would exceed any
// gain a sensor can have by many orders of magnitude.
constexpr double kTiny = 1e-12;

// √v of a divisor-to-be: the reason when v is zero (division by zero) or negative.
std::string check_root_divisor(double v, const char* what) {
  if (!std::isfinite(v)) return std::string(what) + " is not finite";
  if (v < -kTiny)
    return std::string("root of a negative number: ") + what + " = " + detail::num(v);
  if (v <= kTiny) return std::string("division by zero: ") + what + " = " + detail::num(v);
  return {};
}

}  // namespace

std::string rls_coefficients_to_genes(const std::array<double, 6>& a, Genes9& genes) {
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(a[i])) return "coefficient a" + std::to_string(i) + " is not finite";
  if (auto e = check_root_divisor(a[1], "a1 = (1-k00)²/(1-k22)²"); !e.empty()) return e;
  if (auto e = check_root_divisor(a[3], "a3 = (1-k11)²/(1-k22)²"); !e.empty()) return e;
  const double q = (a[0] * a[0] / a[1] + a[2] * a[2] / a[3] + a[4] * a[4]) - a[5];
  if (auto e = check_root_divisor(q, "1/(1-k22)² = a0²/a1 + a2²/a3 + a4² - a5"); !e.empty())
    return e;
  const double d2 = 1.0 / std::sqrt(q);
  const double r1 = std::sqrt(a[1]), r3 = std::sqrt(a[3]);
  genes = Genes9{d2 * a[0] / r1, d2 * a[2] / r3, d2 * a[4],
                 1.0 - d2 * r1, 0.0, 1.0 - d2 * r3, 0.0, 0.0, 1.0 - d2};
  for (double g : genes)
    if (!std::isfinite(g)) return "the converted genes are not finite";
  return {};
}

Fit fit_rls(std::span<const Vec3d> samples, const RlsOptions& options) {
  Fit fit;
  fit.extra["misalignment"] = "not estimated (6-coefficient model)";
  fit.extra["initial_covariance"] = options.initial_covariance;
  fit.extra["forgetting"] = options.forgetting;
  if (!(options.initial_covariance > 0.0) || !std::isfinite(options.initial_covariance)) {
    fit.error = Error(Fault::input, "the initial covariance must be positive and finite, not " +
                                        detail::num(options.initial_covariance));
    return fit;
  }
  if (!(options.forgetting > 0.0 && options.forgetting <= 1.0)) {
    fit.error = Error(Fault::input, "the forgetting factor must be in (0, 1], not " +
                                        detail::num(options.forgetting));
    return fit;
  }
  if (auto e = detail::check_samples(samples, 6); !e.empty()) {
    fit.error = Error(Fault::input, e);
    return fit;
  }
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  // Start from the identity correction (a1 = a3 = 1, a5 = -1): the samples are normalised to a
  // unit sphere, so it is the natural prior that the initial covariance weighs.
  Vec6 theta;
  theta << 0.0, 1.0, 0.0, 1.0, 0.0, -1.0;
  Mat6 p = Mat6::Identity() * options.initial_covariance;
  const double lambda = options.forgetting;
  for (const Vec3d& n : samples) {
    Vec6 phi;
    phi << -2.0 * n[0], n[0] * n[0], -2.0 * n[1], n[1] * n[1], -2.0 * n[2], 1.0;
    const double y = -n[2] * n[2];
    const Vec6 pphi = p * phi;
    const Vec6 gain = pphi / (lambda + phi.dot(pphi));
    theta += gain * (y - phi.dot(theta));
    p = (p - gain * pphi.transpose()) / lambda;
    // Keep P symmetric against rounding, which otherwise accumulates over thousands of updates.
    p = 0.5 * (p + p.transpose()).eval();
    ++fit.iterations;
  }
  std::array<double, 6> a{};
  for (int i = 0; i < 6; ++i) a[i] = theta[i];
  fit.extra["coefficients"] = a;
  if (auto e = rls_coefficients_to_genes(a, fit.genes); !e.empty()) {
    fit.genes = Genes9{};
    fit.error = Error(Fault::failed, "cannot convert the linearised coefficients: " + e);
    return fit;
  }
  detail::summarise(fit, samples);
  if (auto e = check_genes(fit.genes, samples); !e.empty()) fit.error = Error(Fault::failed, e);
  return fit;
}

}  // namespace ahrs::est
