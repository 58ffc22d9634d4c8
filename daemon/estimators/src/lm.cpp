// Levenberg-Marquardt over the nine genes, minimising F = Σ r_i², r_i = 1 - |e_i|,
// e_i = A·n_i - b, A = I - K (lower-triangular), b = ΔX. The reference optimum.
//
// Analytic Jacobian: ∂e/∂Δx_j = -u_j and ∂e_i/∂k_ij = -n_j, so with ρ = |e|
//   ∂r/∂Δx_j = e_j/ρ,   ∂r/∂k_ij = e_i·n_j/ρ.
// JᵀJ and Jᵀr (9x9 and 9) are accumulated sample by sample; J itself is never stored.
// Damping follows Marquardt (μ times the diagonal of JᵀJ, so the step is invariant to the scale
// of each gene) with Nielsen's update of μ from the gain ratio.
//
// The accelerometer term λ·Σ(c_i - c̄)², c_i = ĝ_i·e_i/ρ_i, is a sum of squares too: residuals
// d_i = √λ·(c_i - c̄) with Jacobian rows √λ·(∇c_i - ∇c̄), where c̄ is the mean over the samples
// with a gravity direction. Its JᵀJ = λ·(Σ∇c∇cᵀ - n_g·∇c̄∇c̄ᵀ) and Jᵀd = λ·(Σc∇c - n_g·c̄∇c̄)
// come from five running sums, so J is never stored here either. With w = (ĝ - c·u)/ρ,
//   ∂c/∂Δx_j = -w_j,   ∂c/∂k_ij = -w_i·n_j.
// A reduced model (gene mask) solves the same normal equations restricted to the fitted genes;
// the fixed ones never move from 0.
//
// Noise-aware and noise-weighted fits (LmOptions::noise_aware, noise_weighted): lm_noise.cpp.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "common.hpp"
#include "lm_noise.hpp"

namespace ahrs::est {
namespace {

using lm::Mat9;
using lm::Problem;
using lm::Vec9;
using lm::has_direction;
using lm::estimate_noise_var;
using lm::noise_correction;
using lm::weighted_f;
using lm::weighted_hessian;

// |1 - k_ii| below this is a (nearly) singular I - K; the same threshold as check_genes.
constexpr double kSingularBand = 0.05;

struct Normal {
  Mat9 h = Mat9::Zero();  // JᵀJ
  Vec9 g = Vec9::Zero();  // Jᵀr (plus ½∇Q when noise-aware)
  double f = 0;           // F: Σ r² plus the accelerometer term (plus Q when noise-aware)
  double q = 0;           // Q, the noise correction (0 unless noise-aware)
  double sse = 0;         // Σ r² alone
  double s1 = 0, s2 = 0;  // Σ c, Σ c² over the samples with a gravity direction
  std::size_t n_gravity = 0;
};

Genes9 to_genes(const Vec9& v) {
  Genes9 g;
  for (int i = 0; i < 9; ++i) g[i] = v[i];
  return g;
}


// F and, when `derivatives`, JᵀJ and Jᵀr over all nine genes.
Normal evaluate(const Genes9& genes, const Problem& p, bool derivatives) {
  Normal out;
  Vec9 g1 = Vec9::Zero(), gc = Vec9::Zero();  // Σ∇c, Σc∇c
  Mat9 h2 = Mat9::Zero();                     // Σ∇c∇cᵀ
  const bool dip = p.dip();
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const Vec3d& n = p.samples[i];
    const Vec3d e = correct(genes, n);
    const double rho = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const double r = 1.0 - rho;
    out.sse += r * r;
    const bool gravity = dip && has_direction(p.gravity[i]);
    if (gravity) ++out.n_gravity;
    // |e| is not differentiable at e = 0; such a sample contributes no gradient (and c = 0).
    if (!(rho > 0.0)) continue;
    const double u0 = e[0] / rho, u1 = e[1] / rho, u2 = e[2] / rho;
    if (derivatives) {
      Vec9 j;
      j << u0, u1, u2, u0 * n[0], u1 * n[0], u1 * n[1], u2 * n[0], u2 * n[1], u2 * n[2];
      out.h.selfadjointView<Eigen::Lower>().rankUpdate(j);
      out.g += j * r;
    }
    if (!gravity) continue;
    const Vec3d& gd = p.gravity[i];
    const double c = (gd[0] * e[0] + gd[1] * e[1] + gd[2] * e[2]) / rho;
    out.s1 += c;
    out.s2 += c * c;
    if (derivatives) {
      const double w0 = (gd[0] - c * u0) / rho, w1 = (gd[1] - c * u1) / rho,
                   w2 = (gd[2] - c * u2) / rho;
      Vec9 dc;
      dc << -w0, -w1, -w2, -w0 * n[0], -w1 * n[0], -w1 * n[1], -w2 * n[0], -w2 * n[1],
          -w2 * n[2];
      g1 += dc;
      gc += c * dc;
      h2.selfadjointView<Eigen::Lower>().rankUpdate(dc);
    }
  }
  out.f = out.sse;
  if (out.n_gravity > 0) {
    const double ng = static_cast<double>(out.n_gravity);
    out.f += p.weight * (out.s2 - out.s1 * out.s1 / ng);
    if (derivatives) {
      h2 = h2.selfadjointView<Eigen::Lower>();
      out.h = out.h.selfadjointView<Eigen::Lower>();
      out.h += p.weight * (h2 - g1 * g1.transpose() / ng);
      out.g += p.weight * (gc - g1 * (out.s1 / ng));
      return out;
    }
  }
  if (derivatives) out.h = out.h.selfadjointView<Eigen::Lower>();
  return out;
}

// The smooth term added to F: Q when noise-aware, F_w - F when noise-weighted.
double extra_term(const Genes9& genes, const Problem& p) {
  if (p.weighted) return weighted_f(genes, p) - evaluate(genes, p, false).f;
  return noise_correction(genes, p);
}

// F (+ the extra term) and, when `derivatives`, JᵀJ of F alone and the full gradient / 2.
Normal evaluate_full(const Genes9& genes, const Problem& p, bool derivatives) {
  Normal out = evaluate(genes, p, derivatives);
  if (!p.extra()) return out;
  out.q = extra_term(genes, p);
  out.f += out.q;
  if (derivatives && p.weighted) out.h = weighted_hessian(genes, p);
  if (derivatives) {
    // Central differences: Q is smooth and of order n·σ², so a step of 1e-6 leaves a rounding
    // error near 1e-10 in each component, far below what moves the genes (F_w - F: its sums are
    // centred, the same order).
    constexpr double kStep = 1e-6;
    for (int j = 0; j < 9; ++j) {
      if (!(p.mask & (1u << j))) continue;
      Genes9 up = genes, down = genes;
      up[j] += kStep;
      down[j] -= kStep;
      out.g[j] += 0.5 * (extra_term(up, p) - extra_term(down, p)) / (2.0 * kStep);
    }
  }
  return out;
}

double objective(const Genes9& genes, const Problem& p) {
  return evaluate_full(genes, p, false).f;
}

// The fitted genes' indices, in order.
std::vector<int> fitted_indices(uint16_t mask) {
  std::vector<int> idx;
  for (int i = 0; i < 9; ++i)
    if (mask & (1u << i)) idx.push_back(i);
  return idx;
}

Eigen::MatrixXd restrict(const Mat9& m, const std::vector<int>& idx) {
  const auto p = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out(p, p);
  for (Eigen::Index a = 0; a < p; ++a)
    for (Eigen::Index b = 0; b < p; ++b) out(a, b) = m(idx[a], idx[b]);
  return out;
}

Eigen::VectorXd restrict(const Vec9& v, const std::vector<int>& idx) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t a = 0; a < idx.size(); ++a) out[static_cast<Eigen::Index>(a)] = v[idx[a]];
  return out;
}

// One Levenberg-Marquardt descent from `start` over the genes idx.
struct Run {
  Vec9 theta = Vec9::Zero();
  Normal ne;
  Eigen::MatrixXd h;
  double mu = 0;
  int iterations = 0;
  const char* termination = nullptr;
  int collapsed = -1;  // gene of the diagonal element that entered the singular band
  double last_decrease = 0;
};

Run iterate(const Problem& prob, const Genes9& start, const std::vector<int>& idx,
            const LmOptions& options) {
  Run out;
  Vec9& theta = out.theta;
  for (int i = 0; i < 9; ++i) theta[i] = start[i];
  Normal& ne = out.ne;
  ne = evaluate_full(start, prob, true);
  Eigen::MatrixXd& h = out.h;
  h = restrict(ne.h, idx);
  Eigen::VectorXd g = restrict(ne.g, idx);
  double& mu = out.mu;
  mu = 1e-3 * h.diagonal().maxCoeff();
  double nu = 2.0;
  const char*& termination = out.termination;
  int& collapsed = out.collapsed;
  double& last_decrease = out.last_decrease;
  const std::size_t p = idx.size();
  while (out.iterations < options.max_iterations && termination == nullptr) {
    ++out.iterations;
    if (ne.f - ne.q == 0.0) {
      termination = "exact fit";
      break;
    }
    // A zero diagonal (a gene the data do not touch) still gets a little damping.
    const double floor = 1e-12 * std::max(h.diagonal().maxCoeff(), 1e-300);
    const Eigen::VectorXd damp = h.diagonal().cwiseMax(floor);
    Eigen::MatrixXd lhs = h;
    lhs.diagonal() += mu * damp;
    const Eigen::VectorXd delta = lhs.ldlt().solve(-g);
    if (!delta.allFinite()) break;
    if (delta.norm() <= 1e-15 * (theta.norm() + 1e-15)) {
      termination = "step below rounding";
      break;
    }
    Vec9 trial = theta;
    for (std::size_t a = 0; a < p; ++a) trial[idx[a]] += delta[static_cast<Eigen::Index>(a)];
    const double f_trial = objective(to_genes(trial), prob);
    // Decrease of F predicted by the Gauss-Newton model |r + Jδ|²: μ·δᵀDδ - δᵀg.
    const double predicted = mu * delta.dot(damp.cwiseProduct(delta)) - delta.dot(g);
    if (f_trial < ne.f && predicted > 0.0) {
      // Relative to F itself: F + Q is near 0 when noise-aware (Q takes out the noise's share).
      last_decrease = (ne.f - f_trial) / (ne.f - ne.q);
      const double ratio = (ne.f - f_trial) / predicted;
      theta = trial;
      ne = evaluate_full(to_genes(theta), prob, true);
      h = restrict(ne.h, idx);
      g = restrict(ne.g, idx);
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
  return out;
}

// The first reason the samples and gravity cannot be fitted with p genes, or "".
std::string bad_input(std::span<const Vec3d> samples, const LmOptions& options, std::size_t p) {
  if (auto e = detail::check_samples(samples, p); !e.empty()) return e;
  if (!options.gravity.empty() && options.gravity.size() != samples.size())
    return "gravity has " + std::to_string(options.gravity.size()) + " entries for " +
           std::to_string(samples.size()) + " samples";
  for (std::size_t i = 0; i < options.gravity.size(); ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(options.gravity[i][j]))
        return "gravity of sample " + std::to_string(i) + " axis " + std::to_string(j) +
               " is not finite";
  return "";
}

// The first option out of its range, or "".
std::string bad_options(const LmOptions& options) {
  if (options.max_iterations < 1 || !(options.tolerance >= 0.0) ||
      !std::isfinite(options.tolerance))
    return "max_iterations must be at least 1 and the tolerance finite and >= 0";
  if (options.gene_mask == 0 || (options.gene_mask & ~kAllGenes) != 0)
    return "gene mask " + std::to_string(options.gene_mask) +
           " must select at least one of the nine genes and no other bit";
  if (options.noise_aware && options.noise_weighted)
    return "noise_aware and noise_weighted are two answers to the same bias: choose one";
  if (!(options.noise_sigma >= 0.0) || !std::isfinite(options.noise_sigma))
    return "noise_sigma must be finite and >= 0 (0: estimated)";
  if (!(options.dip_weight >= 0.0) || !std::isfinite(options.dip_weight))
    return "the accelerometer weight must be finite and >= 0";
  return "";
}

// The descent's start (fixed genes 0), recorded in fit.extra with where it came from.
Genes9 choose_start(std::span<const Vec3d> samples, const LmOptions& options, Fit& fit) {
  Genes9 start{};
  if (options.start) {
    start = *options.start;
    fit.extra["start"] = "given";
  } else if (options.gene_mask != kAllGenes) {
    // A reduced model is for data that do not determine an ellipsoid, so the ellipsoid fit is
    // no start for it; normalised samples lie near the unit sphere, so the identity is.
    fit.extra["start"] = "identity (reduced model)";
  } else {
    const Fit ell = fit_ellipsoid(samples);
    if (ell.ok()) {
      start = ell.genes;
      fit.extra["start"] = "ellipsoid fit";
    } else {
      // Normalised samples lie near the unit sphere, so the identity is a reasonable start.
      fit.extra["start"] = "identity (ellipsoid fit failed: " + ell.why() + ")";
    }
  }
  for (int i = 0; i < 9; ++i)
    if (!(options.gene_mask & (1u << i))) start[i] = 0.0;
  return start;
}

// The noise-aware descents from the plain minimum (LmOptions::noise_aware).
void descend_noise_aware(Problem& prob, Run& run, const std::vector<int>& idx,
                         std::span<const Vec3d> samples, const LmOptions& options, Fit& fit) {
  const std::size_t p = idx.size();
  // From the plain minimum, twice: σ² estimated at the plain fit is biased by the same O(σ²)
  // as the genes, so it is estimated once more at the corrected fit (a further round moves σ
  // by less than 1e-4 of itself on bench/limited_rotation).
  const bool given = options.noise_sigma > 0.0;
  for (int round = 0; round < (given ? 1 : 2); ++round) {
    prob.noise_var = given ? options.noise_sigma * options.noise_sigma
                           : estimate_noise_var(to_genes(run.theta), samples, p);
    run = iterate(prob, to_genes(run.theta), idx, options);
    fit.iterations += run.iterations;
    if (run.termination == nullptr || run.collapsed >= 0) break;
  }
  fit.extra["noise_sigma"] = std::sqrt(prob.noise_var);
  fit.extra["noise_sigma_source"] = given ? "given" : "estimated";
  fit.extra["noise_correction"] = -run.ne.q;
}

// The mean cosine of the angle between each sample (uncorrected) and its gravity direction:
// the noise-weighted dip term's reference, fixed for the descent.
double raw_dip_reference(const Problem& prob, std::span<const Vec3d> samples,
                         const LmOptions& options) {
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < samples.size() && prob.dip(); ++i) {
    if (!has_direction(options.gravity[i])) continue;
    const Vec3d& n = samples[i];
    const Vec3d& g = options.gravity[i];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0)) continue;
    sum += (g[0] * n[0] + g[1] * n[1] + g[2] * n[2]) / len;
    ++count;
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

// The noise-weighted descent from the plain minimum (LmOptions::noise_weighted).
void descend_noise_weighted(Problem& prob, Run& run, const std::vector<int>& idx,
                            std::span<const Vec3d> samples, const LmOptions& options, Fit& fit) {
  prob.weighted = true;
  prob.ref = raw_dip_reference(prob, samples, options);
  prob.dip_scale = 1.0 - prob.ref * prob.ref;
  run = iterate(prob, to_genes(run.theta), idx, options);
  fit.iterations += run.iterations;
  fit.extra["noise_weighted_total"] = run.ne.f;
  // Not used by the fit; reported so that a user can compare it with the sensor's own noise (the
  // correction assumes white isotropic noise, bench/README, "The accelerometer term on a vehicle
  // that cannot tumble").
  fit.extra["noise_sigma"] =
      std::sqrt(estimate_noise_var(to_genes(run.theta), samples, idx.size()));
  fit.extra["noise_sigma_source"] = "estimated (not used by the noise-weighted fit)";
}

// The accelerometer term at the end: its weight, total and the dip's mean and spread.
void report_dip(const Problem& prob, const Normal& ne, const LmOptions& options, Fit& fit) {
  if (!prob.dip()) return;
  fit.extra["dip_weight"] = options.dip_weight;
  fit.extra["dip_count"] = ne.n_gravity;
  fit.extra["total"] = ne.f - ne.q;
  if (ne.n_gravity > 0) {
    const double ng = static_cast<double>(ne.n_gravity);
    fit.extra["dip_mean"] = ne.s1 / ng;
    fit.extra["dip_spread"] = std::sqrt(std::max(0.0, (ne.s2 - ne.s1 * ne.s1 / ng) / ng));
  }
}

// Why a descent that stopped without converging failed, or "" when it converged.
std::string unconverged_error(const Run& run, const Problem& prob, int iterations) {
  if (run.collapsed >= 0) {
    static const char* const names[9] = {"", "", "", "1 - k00", "", "1 - k11", "", "", "1 - k22"};
    return std::string("degenerate solution: ") + names[run.collapsed] + " fell to " +
           detail::num(1.0 - run.theta[run.collapsed]) +
           " (F decreases towards I - K singular, every sample corrected to one point)";
  }
  if (run.termination == nullptr)
    // On data that hardly determine some genes (e.g. yaw-only with all nine), F + Q can be too
    // flat for the Gauss-Newton matrix of F alone to lead; say which fit it was.
    return std::string(prob.weighted            ? "the noise-weighted fit "
                       : prob.noise_var > 0.0 ? "the noise-aware fit "
                                              : "") +
           "did not converge in " + std::to_string(iterations) +
           " iterations (last relative decrease of F " + detail::num(run.last_decrease) + ")";
  return "";
}

// Every fitted gene must be determined by the data: JᵀJ of the fitted genes at the optimum must
// have full rank (planar data or a narrow band leave directions in which F does not change).
// When it has, the standard errors into fit.extra; else the reason.
std::string check_determined(const Run& run, const Problem& prob, const std::vector<int>& idx,
                             std::size_t n_samples, Fit& fit) {
  const std::size_t p = idx.size();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(run.h);
  const Eigen::VectorXd ev = eig.eigenvalues();
  const auto last = static_cast<Eigen::Index>(p) - 1;
  if (!(ev[0] > 1e-12 * ev[last]))
    return "degenerate solution: the samples do not determine all " + std::to_string(p) +
           " fitted parameters (JᵀJ condition " + detail::num(ev[0] / ev[last]) +
           "); cover more of the sphere" + (p == 9 ? " or fit a reduced model" : "");
  // Standard errors from the Gauss-Newton covariance σ²(JᵀJ)⁻¹, σ² = F/(n - p) (noise-weighted:
  // F_w and its own JᵀJ, whose residuals are in units of σ).
  const Normal& ne = run.ne;
  const double dof = static_cast<double>(n_samples) - static_cast<double>(p);
  const Eigen::MatrixXd cov = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() *
                              eig.eigenvectors().transpose() *
                              (dof > 0 ? (prob.weighted ? ne.f : ne.f - ne.q) / dof : 0.0);
  nlohmann::json se = nlohmann::json::array();
  for (int i = 0; i < 9; ++i) se.push_back(nullptr);
  for (std::size_t a = 0; a < p; ++a) {
    const auto k = static_cast<Eigen::Index>(a);
    se[static_cast<std::size_t>(idx[a])] = std::sqrt(std::max(cov(k, k), 0.0));
  }
  fit.extra["std_error"] = se;
  return "";
}

}  // namespace

Fit fit_lm(std::span<const Vec3d> samples, const LmOptions& options) {
  Fit fit;
  if (auto e = bad_options(options); !e.empty()) {
    fit.error = Error(Fault::input, e);
    return fit;
  }
  const std::vector<int> idx = fitted_indices(options.gene_mask);
  if (auto e = bad_input(samples, options, idx.size()); !e.empty()) {
    fit.error = Error(Fault::input, e);
    return fit;
  }
  Problem prob{samples, options.gravity, options.dip_weight, options.gene_mask};
  prob.correct_magnitude = options.correct_magnitude;
  prob.correct_dip = options.correct_dip;
  nlohmann::json fitted = nlohmann::json::array(), fixed = nlohmann::json::array();
  for (int i = 0; i < core::kGeneCount; ++i)
    (options.gene_mask & (1u << i) ? fitted : fixed).push_back(kGeneNames[i]);
  fit.extra["fitted"] = fitted;
  fit.extra["fixed"] = fixed;

  const Genes9 start = choose_start(samples, options, fit);
  for (double v : start)
    if (!std::isfinite(v)) {
      fit.error = Error(Fault::failed, "the start is not finite");
      return fit;
    }
  fit.extra["start_genes"] = start;

  Run run = iterate(prob, start, idx, options);
  fit.iterations = run.iterations;
  const auto converged = [&] { return run.termination != nullptr && run.collapsed < 0; };
  if (options.noise_aware && converged())
    descend_noise_aware(prob, run, idx, samples, options, fit);
  if (options.noise_weighted && converged())
    descend_noise_weighted(prob, run, idx, samples, options, fit);
  fit.genes = to_genes(run.theta);
  fit.extra["mu"] = run.mu;
  report_dip(prob, run.ne, options, fit);
  if (auto e = unconverged_error(run, prob, fit.iterations); !e.empty()) {
    fit.error = Error(Fault::failed, e);
    detail::summarise(fit, samples);
    return fit;
  }
  fit.extra["termination"] = run.termination;
  detail::summarise(fit, samples);
  if (auto e = check_genes(fit.genes, samples); !e.empty()) {
    fit.error = Error(Fault::failed, e);
    return fit;
  }
  if (auto e = check_determined(run, prob, idx, samples.size(), fit); !e.empty())
    fit.error = Error(Fault::failed, e);
  return fit;
}

}  // namespace ahrs::est
