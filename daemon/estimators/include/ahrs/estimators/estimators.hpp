// Host-side estimators that check and complement the board's GA: the paper's RLS and a
// Levenberg-Marquardt reference. They work in the same normalised units as the GA (samples
// n = (counts - centre) / scale from the core's normalisation), so the conversion back to input
// units is shared with the GA (daemon/hostcal).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/core/model.hpp"
#include "ahrs/error.hpp"

namespace ahrs::est {

using Vec3d = std::array<double, 3>;
using Genes9 = std::array<double, 9>;

// Result of one estimator, in normalised units. genes follow the paper's order
// {Δx0, Δx1, Δx2, k00, k10, k11, k20, k21, k22}; corrected = n - K·n - ΔX.
// error (Failable): Fault::input when the samples or options cannot be used, Fault::failed
// when the fit gave no usable result; one sentence saying what went wrong.
struct Fit : Failable {
  std::array<double, 9> genes{};
  double sse = 0;       // Σ (1 - |corrected|)² over the samples given
  double rms = 0;       // sqrt(sse / n)
  double mean_abs = 0;  // Σ |1 - |corrected|| / n
  int iterations = 0;
  nlohmann::json extra = nlohmann::json::object();  // method-specific fields, added to the output
};

struct RlsOptions {
  double initial_covariance = 1e3;  // P0 = initial_covariance · I
  double forgetting = 1.0;          // λ in (0, 1]
};

// Every gene fitted: bit i set = gene i (paper order) fitted, clear = held at 0 and not
// calibrated (the core's GaSettings::gene_mask uses the same bits).
using ahrs::core::kAllGenes;  // firmware/core model.hpp
using ahrs::core::kYawGenes;  // the yaw-only reduced model (firmware/core model.hpp)
using ahrs::core::kGeneNames;  // the genes' names (firmware/core model.hpp)

struct LmOptions {
  int max_iterations = 200;
  double tolerance = 1e-12;  // relative decrease of F that ends the iteration
  // Starting genes; when empty, the closed-form ellipsoid fit (or, if that fails or the model is
  // reduced, the identity).
  // Genes outside gene_mask are set to 0 whatever the start says.
  std::optional<Genes9> start{};
  // Genes fitted (kAllGenes, kYawGenes or any other non-empty subset of the nine).
  uint16_t gene_mask = kAllGenes;
  // The accelerometer term of the core's fitness (firmware/core fitness.hpp): with
  // dip_weight λ > 0 and gravity given (one entry per sample: its unit gravity direction, or
  // (0, 0, 0) for a sample without one), F = Σ r² + λ·(Σ c² - (Σ c)²/n_g) with the dip cosine
  // c = ĝ·X/|X| over the n_g samples that have a direction: the same F the GA minimises.
  std::span<const Vec3d> gravity{};
  double dip_weight = 0.0;
  // Noise-aware fit (adjusted least squares). Magnetometer noise of σ per axis biases the minimum
  // of F by O(σ²): E[(1 - |e|)²] and E[spread of c] grow with the noise carried through the
  // correction, σ²·AAᵀ (A = I - K), so F prefers genes that shrink A where the data hold it poorly
  // (the vertical terms of a vehicle that cannot tumble). With noise_aware, F minus the expected
  // noise contribution to second order in σ is minimised (see lm.cpp), σ estimated from the
  // magnitude residual at the fit unless noise_sigma > 0 gives it (normalised units, per axis, the
  // same on every axis). The accelerometer's own noise is not corrected for: its effect is two
  // orders smaller (bench/README, "The accelerometer term on a vehicle that cannot tumble").
  bool noise_aware = false;
  double noise_sigma = 0.0;
  // Which terms are corrected (for the measurement that tells which one is biased; both in use).
  bool correct_magnitude = true;
  bool correct_dip = true;
  // Noise-weighted fit, needing no σ (exclusive with noise_aware): each residual divided by its
  // own noise variance up to σ², (1 - |e|)²/uᵀAAᵀu and (c - m)²/wᵀAAᵀw (see lm.cpp), so the
  // noise's share of the objective no longer depends on the genes. extra: noise_weighted_total,
  // and noise_sigma, the σ the magnitude residual at the fit implies (reported, not used).
  bool noise_weighted = false;
};

// The paper's linearised 6-coefficient model (section 1) by recursive least squares, converted
// back to bias and diagonal gains; misalignment is reported as zero (and said so in `extra`).
// The filter starts from the identity correction; one update per sample (iterations = n).
// extra: misalignment, initial_covariance, forgetting, coefficients (a0..a5).
// kRlsGenes: the genes it fits (the bias and the diagonal).
inline constexpr uint16_t kRlsGenes = (1u << core::kDx0) | (1u << core::kDx1) |
                                      (1u << core::kDx2) | (1u << core::kK00) |
                                      (1u << core::kK11) | (1u << core::kK22);
Fit fit_rls(std::span<const Vec3d> normalised, const RlsOptions& options);

// Levenberg-Marquardt over the genes of options.gene_mask (all nine by default; the others held
// at 0) minimising F on the whole dataset, with the accelerometer term when options ask for it,
// started from a closed-form ellipsoid fit, with the GA's mirror and degeneracy guards. Errors:
// no convergence within max_iterations (per descent: the plain one, then each noise-aware one,
// whose error says so); a diagonal element of I - K entering |1 - k_ii| < 0.05 on
// the way (F's infimum is the collapse of every sample onto one point, which LM follows on poorly
// covered data); the guards of check_genes on the result; JᵀJ of the fitted genes rank-deficient
// at the optimum (the data do not determine them, e.g. one plane); gravity not one entry per
// sample, or a mask that is empty or has bits above gene 8. extra: start, start_genes,
// termination, mu, fitted and fixed (gene names), std_error (per gene from σ²(JᵀJ)⁻¹ over the
// fitted genes, σ² = F/(n - p); null for a fixed gene), and with the accelerometer term
// dip_weight, dip_count, dip_mean, dip_spread (standard deviation of c) and total (the F above;
// sse stays the magnitude term alone); with noise_aware also noise_sigma (the σ used, normalised
// units), noise_sigma_source ("given" or "estimated") and noise_correction (the expected noise
// contribution subtracted from total, which stays the uncorrected F).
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
