// Levenberg-Marquardt refinement of a GA result, on the board, in float32.
//
// The GA ends near the optimum but not at it (its subsets are noisy and its step never reaches
// zero); a few Gauss-Newton steps from its answer reach the optimum itself, for a small part of
// the GA's cost. The objective is the host's best (daemon/estimators, lm.cpp and lm_noise.cpp):
//  - magnitude only: F = Σ r²,  r = 1 - |A·n - ΔX|, the GA's own fitness;
//  - with the accelerometer term, the noise-weighted form, each residual divided by its own noise
//    variance up to the common σ² (P = AAᵀ, u = e/|e|, c = ĝ·u, w = (ĝ - c·u)/|e|):
//      F_w = Σ r²/uᵀPu + λ·(1 - ref²)·Σ (d - m)²/wᵀPw,   d = c - ref,
//    m the weighted mean of d, ref the GA's reference of the dip sums (the mean dip cosine at the
//    identity, fitness.hpp). Its minimum has no O(σ²) pull towards a smaller A, the bias that
//    makes a vehicle that cannot tumble point wrong (bench/README.md).
// The gradient is analytic (the derivation is in refine.cpp), the Gauss-Newton matrix is F_w's
// with the weights held, as on the host; the step solves (H + μ·diag H)δ = -g over the fitted
// genes by Cholesky, with Marquardt's damping and Nielsen's update of μ.
//
// Everything is float32 with a fixed order of operations and no libm but sqrtf, so the host
// replays the board's refinement bit for bit. No heap: the state is a few hundred bytes.
// Sliced like GaRun: step() does at most a given number of sample visits, so the board keeps
// answering its host and can cancel between slices.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::core {

// Samples summed into one partial sum before it is added to the pass's total: blocked summation
// keeps the float rounding of F near 1e-7 of F, so that F at two nearby genes can be compared.
inline constexpr uint32_t kRefineBlock = 64;
inline constexpr uint32_t kMaxRefineIterations = 100;
// 45 entries of the lower triangle of the symmetric 9×9 Gauss-Newton matrix, row by row.
inline constexpr int kTriangle = kGeneCount * (kGeneCount + 1) / 2;

// The default on-device method: the GA with this many generations (the paper's Table 1 otherwise),
// then at most this many refinement trials. bench/README.md measures it.
inline constexpr uint32_t kOnboardGenerations = 100;
inline constexpr uint32_t kOnboardRefineIterations = 20;

struct RefineSettings {
  uint32_t iterations = 12;       // LM trials at most (each one pass over the dataset); >= 1
  float dip_weight = 0.0f;        // λ; 0: F (magnitude only)
  float accel_tolerance = 0.1f;   // as GaSettings
  float dip_ref = 0.0f;           // the GA's reference of the dip sums (GaRun: dip_ref)
  uint16_t gene_mask = kAllGenes;
};

[[nodiscard]] Status validate(const RefineSettings& s);

struct RefineProgress {
  uint32_t iteration;   // trials completed
  uint32_t iterations;  // of at most this many
  float objective;      // at the current genes
};

struct RefineResult {
  Genes genes{};               // the refined genes (the start when no step lowered the objective)
  Genes start_genes{};         // where it started: the GA's genes
  float objective = 0.0f;      // F or F_w at genes
  float start_objective = 0.0f;  // at the GA's genes
  uint32_t iterations = 0;     // trials made (passes over the dataset after the first)
  uint32_t accepted = 0;       // trials that lowered the objective
};

// The objective's sums over the whole dataset (or a part of it) at one set of genes. F_w's dip
// part enters with the weight λ' = λ·(1 - ref²), known before the pass, so it is folded in as
// the sums are gathered: one triangle and four vectors per sample (refine_sums.cpp).
struct RefineSums {
  // Σ ∇r∇rᵀ/q + λ'·Σ ∇c∇cᵀ/v, lower triangle (weights held, as on the host); F: Σ ∇r∇rᵀ.
  float h[kTriangle];
  // Half the gradient but for the parts that need the weighted mean m of d, known at the end:
  //   g  = Σ (r/q)∇r - (r²/2q²)∇q + λ'·Σ d∇c/v - d²∇v/2v²    (F: Σ r∇r)
  //   gm = λ'·Σ ∇c/v - d∇v/v²,   gmm = λ'·Σ ∇v/v²:   ½∇F_w = g - m·gm - (m²/2)·gmm
  float g[kGeneCount], gm[kGeneCount], gmm[kGeneCount];
  float gc[kGeneCount];  // Σ ∇c/v, for the matrix's -λ'(Σ∇c/v)(Σ∇c/v)ᵀ/Σ(1/v)
  float f;               // F, or the magnitude part of F_w
  float t0, t1, t2;      // Σ1/v, Σd/v, Σd²/v
};

class RefineRun {
 public:
  // From `start` (normalised units, unfitted genes 0). The dataset must stay unchanged and alive
  // until finish().
  [[nodiscard]] Status start(const Dataset& data, const Normalisation& norm, const Genes& start,
                             const RefineSettings& s);

  // Visits up to max_samples samples (at least one block). Returns true once done.
  bool step(uint32_t max_samples);

  [[nodiscard]] bool done() const { return running_ && finished_; }
  RefineProgress progress() const;
  [[nodiscard]] Status finish(RefineResult& out);
  void cancel() { running_ = false; }

  // The objective alone at genes g over the whole dataset (tests, tools): F or F_w.
  static float objective(const Genes& g, const Dataset& data, const Normalisation& norm,
                         const RefineSettings& s);

 private:
  void begin_pass();
  void end_pass();
  bool propose();

  const Dataset* data_ = nullptr;
  Normalisation norm_{};
  float inv_scale_ = 1.0f;
  RefineSettings settings_{};
  bool dip_ = false;
  bool running_ = false;
  bool finished_ = false;
  Genes start_{};          // as given to start()
  Genes current_{};        // accepted genes
  Genes trial_{};          // the genes being evaluated
  RefineSums at_current_{};  // the sums at current_ (completed)
  RefineSums pass_{};        // the pass in progress (at trial_)
  float f_current_ = 0.0f;   // objective at current_
  float f_start_ = 0.0f;
  float mu_ = 0.0f, nu_ = 2.0f;
  float predicted_ = 0.0f;   // decrease of the objective the model predicts for the trial
  uint32_t next_sample_ = 0;
  uint32_t trials_ = 0;
  uint32_t accepted_ = 0;
  bool first_pass_ = true;
  uint8_t fitted_[kGeneCount];
  uint32_t fitted_count_ = 0;
};

// The refinement of a GA run with these settings: the GA's accelerometer term (weight,
// tolerance), its genes and its dip reference (GaResult::dip_ref).
RefineSettings refine_settings_of(const GaSettings& s, float dip_ref, uint32_t iterations);

// The GA's result replaced by the refined genes, as GaRun::finish reports a result: the fitness
// over the whole dataset (with the dip statistics whenever the data have an accelerometer) and
// check_solution's verdict.
[[nodiscard]] Status refined_result(const Dataset& data, const GaSettings& s,
                                    const RefineResult& r, GaResult& io);

// The on-device method "GA, then refinement" after the GA, in one call (host replays, tests):
// what the board does in slices. The refinement runs only on a GA result that passed
// check_solution (ga_status ok); otherwise `io` and its status are returned unchanged and
// `out` holds the GA's genes with no trial.
[[nodiscard]] Status refine_ga_result(const Dataset& data, const GaSettings& s,
                                      uint32_t iterations, Status ga_status, GaResult& io,
                                      RefineResult& out);

}  // namespace ahrs::core
