// Host-side estimators that check and complement the board's GA: the paper's RLS and a
// Levenberg-Marquardt reference. They work in the same normalised units as the GA (samples
// n = (counts - centre) / scale from the core's normalisation), so the conversion back to input
// units is shared with the GA (daemon/hostcal).
#pragma once
#include <array>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

namespace ahrs::est {

using Vec3d = std::array<double, 3>;
using Genes9 = std::array<double, 9>;

// Result of one estimator, in normalised units. genes follow the paper's order
// {Δx0, Δx1, Δx2, k00, k10, k11, k20, k21, k22}; corrected = n - K·n - ΔX.
struct Fit {
  std::string error;  // empty on success; otherwise one sentence saying what went wrong
  std::array<double, 9> genes{};
  double sse = 0;       // Σ (1 - |corrected|)² over the samples given
  double rms = 0;       // sqrt(sse / n)
  double mean_abs = 0;  // Σ |1 - |corrected|| / n
  int iterations = 0;
  nlohmann::json extra = nlohmann::json::object();  // method-specific fields, added to the output
  [[nodiscard]] bool ok() const { return error.empty(); }
};

struct RlsOptions {
  double initial_covariance = 1e3;  // P0 = initial_covariance · I
  double forgetting = 1.0;          // λ in (0, 1]
};

struct LmOptions {
  int max_iterations = 200;
  double tolerance = 1e-12;  // relative decrease of F that ends the iteration
  // Starting genes; when empty, the closed-form ellipsoid fit (or, if that fails, the identity).
  std::optional<Genes9> start{};
};

// The paper's linearised 6-coefficient model (section 1) by recursive least squares, converted
// back to bias and diagonal gains; misalignment is reported as zero (and said so in `extra`).
// The filter starts from the identity correction; one update per sample (iterations = n).
// extra: misalignment, initial_covariance, forgetting, coefficients (a0..a5).
Fit fit_rls(std::span<const Vec3d> normalised, const RlsOptions& options);

// Levenberg-Marquardt over all nine parameters minimising F on the whole dataset, started from a
// closed-form ellipsoid fit, with the GA's mirror and degeneracy guards. Errors: no convergence
// within max_iterations; a diagonal element of I - K entering |1 - k_ii| < 0.05 on the way (F's
// infimum is the collapse of every sample onto one point, which LM follows on poorly covered
// data); the guards of check_genes on the result; JᵀJ rank-deficient at the optimum (the data do
// not determine all nine genes, e.g. one plane). extra: start, start_genes, termination, mu and
// std_error (the nine standard errors from σ²(JᵀJ)⁻¹, σ² = F/(n - 9)).
Fit fit_lm(std::span<const Vec3d> normalised, const LmOptions& options);

// Closed-form ellipsoid fit: general quadric by algebraic least squares, then the lower-triangular
// factor (positive diagonal) of its shape matrix, so the genes follow the model above. Error when
// the quadric is not a real ellipsoid (partial or planar data, or too much noise).
Fit fit_ellipsoid(std::span<const Vec3d> normalised);

// The paper's coefficients a0..a5 of
//   -2x0·a0 + x0²·a1 - 2x1·a2 + x1²·a3 - 2x2·a4 + a5 = -x2²
// converted to genes (Δx0..2, k00, k11, k22; misalignment zero). Returns an empty string, or the
// reason the conversion is impossible (a division by zero or the root of a negative number).
std::string rls_coefficients_to_genes(const std::array<double, 6>& a, Genes9& genes);

// The GA's mirror and degeneracy guards (as ahrs::core::check_solution, in double): empty, or why
// the solution is rejected. Mirror: a diagonal element of I - K not positive. Degenerate: I - K
// (nearly) singular, or the corrected samples collapsed towards one direction.
std::string check_genes(const Genes9& genes, std::span<const Vec3d> normalised);

// n - K·n - ΔX.
Vec3d correct(const Genes9& genes, const Vec3d& n);

}  // namespace ahrs::est
