// Levenberg-Marquardt over the nine genes, minimising F = Σ r_i², r_i = 1 - |e_i|,
// e_i = A·n_i - b, A = I - K (lower-triangular), b = ΔX. The reference optimum.
//
// Analytic Jacobian: ∂e/∂Δx_j = -u_j and ∂e_i/∂k_ij = -n_j, so with ρ = |e|
//   ∂r/∂Δx_j = e_j/ρ,   ∂r/∂k_ij = e_i·n_j/ρ.
// JᵀJ and Jᵀr (9x9 and 9) are accumulated sample by sample; J itself is never stored.
// Damping follows Marquardt (μ times the diagonal of JᵀJ, so the step is invariant to the scale
// of each gene) with Nielsen's update of μ from the gain ratio.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace ahrs::est {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// |1 - k_ii| below this is a (nearly) singular I - K; the same threshold as check_genes.
constexpr double kSingularBand = 0.05;

struct Normal {
  Mat9 h = Mat9::Zero();  // JᵀJ
  Vec9 g = Vec9::Zero();  // Jᵀr
  double f = 0;           // Σ r²
};

Genes9 to_genes(const Vec9& v) {
  Genes9 g;
  for (int i = 0; i < 9; ++i) g[i] = v[i];
  return g;
}

double objective(const Genes9& genes, std::span<const Vec3d> samples) {
  double f = 0;
  for (const Vec3d& n : samples) {
    const Vec3d e = correct(genes, n);
    const double r = 1.0 - std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    f += r * r;
  }
  return f;
}

Normal normal_equations(const Genes9& genes, std::span<const Vec3d> samples) {
  Normal out;
  for (const Vec3d& n : samples) {
    const Vec3d e = correct(genes, n);
    const double rho = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const double r = 1.0 - rho;
    out.f += r * r;
    // |e| is not differentiable at e = 0; such a sample contributes no gradient.
    if (!(rho > 0.0)) continue;
    const double u0 = e[0] / rho, u1 = e[1] / rho, u2 = e[2] / rho;
    Vec9 j;
    j << u0, u1, u2, u0 * n[0], u1 * n[0], u1 * n[1], u2 * n[0], u2 * n[1], u2 * n[2];
    out.h.selfadjointView<Eigen::Lower>().rankUpdate(j);
    out.g += j * r;
  }
  out.h = out.h.selfadjointView<Eigen::Lower>();
  return out;
}

}  // namespace

Fit fit_lm(std::span<const Vec3d> samples, const LmOptions& options) {
  Fit fit;
  if (options.max_iterations < 1 || !(options.tolerance >= 0.0) ||
      !detail::finite(options.tolerance)) {
    fit.error = "max_iterations must be at least 1 and the tolerance finite and >= 0";
    return fit;
  }
  if (auto e = detail::check_samples(samples, 9); !e.empty()) {
    fit.error = e;
    return fit;
  }

  Genes9 start{};
  if (options.start) {
    start = *options.start;
    fit.extra["start"] = "given";
  } else {
    const Fit ell = fit_ellipsoid(samples);
    if (ell.ok()) {
      start = ell.genes;
      fit.extra["start"] = "ellipsoid fit";
    } else {
      // Normalised samples lie near the unit sphere, so the identity is a reasonable start.
      fit.extra["start"] = "identity (ellipsoid fit failed: " + ell.error + ")";
    }
  }
  for (double v : start)
    if (!detail::finite(v)) {
      fit.error = "the start is not finite";
      return fit;
    }
  fit.extra["start_genes"] = start;

  Vec9 theta;
  for (int i = 0; i < 9; ++i) theta[i] = start[i];
  Normal ne = normal_equations(start, samples);
  double mu = 1e-3 * ne.h.diagonal().maxCoeff();
  double nu = 2.0;
  const char* termination = nullptr;
  int collapsed = -1;  // gene of the diagonal element that entered the singular band
  double last_decrease = 0;
  while (fit.iterations < options.max_iterations && termination == nullptr) {
    ++fit.iterations;
    if (ne.f == 0.0) {
      termination = "exact fit";
      break;
    }
    // A zero diagonal (a gene the data do not touch) still gets a little damping.
    const double floor = 1e-12 * std::max(ne.h.diagonal().maxCoeff(), 1e-300);
    const Vec9 damp = ne.h.diagonal().cwiseMax(floor);
    Mat9 lhs = ne.h;
    lhs.diagonal() += mu * damp;
    const Vec9 delta = lhs.ldlt().solve(-ne.g);
    if (!delta.allFinite()) break;
    if (delta.norm() <= 1e-15 * (theta.norm() + 1e-15)) {
      termination = "step below rounding";
      break;
    }
    const Vec9 trial = theta + delta;
    const double f_trial = objective(to_genes(trial), samples);
    // Decrease of F predicted by the Gauss-Newton model |r + Jδ|²: μ·δᵀDδ - δᵀg.
    const double predicted = mu * delta.dot(damp.cwiseProduct(delta)) - delta.dot(ne.g);
    if (f_trial < ne.f && predicted > 0.0) {
      last_decrease = (ne.f - f_trial) / ne.f;
      const double ratio = (ne.f - f_trial) / predicted;
      theta = trial;
      ne = normal_equations(to_genes(theta), samples);
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
      nu = 2.0;
      if (last_decrease <= options.tolerance)
        termination = "relative decrease of F below tolerance";
      // F has an infimum of zero at I - K -> 0 with |ΔX| = 1 (every sample corrected to one
      // point), which LM follows on poorly covered data. Stop as soon as a diagonal element of
      // I - K enters the band the guards reject, instead of chasing the collapse to rounding.
      for (int d : {3, 5, 8})
        if (std::abs(1.0 - theta[d]) < kSingularBand) collapsed = d;
      if (collapsed >= 0) break;
    } else {
      mu *= nu;
      nu *= 2.0;
      if (!(mu < 1e300)) break;
    }
  }
  fit.genes = to_genes(theta);
  fit.extra["mu"] = mu;
  if (collapsed >= 0) {
    static const char* const names[9] = {"", "", "", "1 - k00", "", "1 - k11", "", "", "1 - k22"};
    fit.error = std::string("degenerate solution: ") + names[collapsed] + " fell to " +
                detail::num(1.0 - theta[collapsed]) +
                " (F decreases towards I - K singular, every sample corrected to one point)";
    detail::summarise(fit, samples);
    return fit;
  }
  if (termination == nullptr) {
    fit.error = "did not converge in " + std::to_string(fit.iterations) +
                " iterations (last relative decrease of F " + detail::num(last_decrease) + ")";
    detail::summarise(fit, samples);
    return fit;
  }
  fit.extra["termination"] = termination;
  detail::summarise(fit, samples);
  if (auto e = check_genes(fit.genes, samples); !e.empty()) {
    fit.error = e;
    return fit;
  }
  // Every gene must be determined by the data: JᵀJ at the optimum must have full rank. Planar
  // data or a narrow band leave directions in which F does not change.
  const Eigen::SelfAdjointEigenSolver<Mat9> eig(ne.h);
  const Vec9 ev = eig.eigenvalues();
  if (!(ev[0] > 1e-12 * ev[8])) {
    fit.error = "degenerate solution: the samples do not determine all nine parameters "
                "(JᵀJ condition " + detail::num(ev[0] / ev[8]) + "); cover more of the sphere";
    return fit;
  }
  // Standard errors from the Gauss-Newton covariance σ²(JᵀJ)⁻¹, σ² = F/(n - 9).
  const double dof = static_cast<double>(samples.size()) - 9.0;
  const Mat9 cov = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() *
                   eig.eigenvectors().transpose() * (dof > 0 ? ne.f / dof : 0.0);
  Genes9 se;
  for (int i = 0; i < 9; ++i) se[i] = std::sqrt(std::max(cov(i, i), 0.0));
  fit.extra["std_error"] = se;
  return fit;
}

}  // namespace ahrs::est
