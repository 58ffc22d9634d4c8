// The vertical axis of a vehicle that can only yaw, on the board, in float32.
//
// Level data calibrate the horizontal axes (the reduced model, kYawGenes) but not the vertical
// one: the vertical reading hardly changes, so its hard iron and its pick-up of the horizontal
// axes (k20, k21) leave the magnitude alone. They do change the dip, the angle between the
// corrected field and gravity, and with the inclination I known (the World Magnetic Model's at
// the place, sent by the host: the board needs no model of its own) every sample gives
//   r = ĝ·X/|X| - sin I,   X the corrected field, ĝ the accelerometer's gravity direction.
// Two Gauss-Newton stages, from the GA's horizontal answer:
//  1. Σ r² over the samples with a gravity direction fits Δx2, k20, k21 alone;
//  2. from there, Σ (1 - |X|)² over every sample plus joint_weight·Σ r² fits the eight genes
//     together (all but k22). Fitted one after the other, the horizontal genes come from the
//     magnitude with the vertical reading uncorrected, which on a sensor whose z axis picks up the
//     horizontal field and at a few degrees of tilt pulls them by a degree of heading; fitted
//     together the vertical reading is corrected while they are fitted (bench/README.md, "The
//     World Magnetic Model and a vehicle that can only yaw").
// k22 stays 0: on level data the vertical scale and Δx2 are one unknown, and Δx2 alone fixes the
// level field. The host's double-precision twins, references for this one, are
// daemon/estimators yaw_vertical.cpp (fit_yaw_vertical, fit_yaw_joint).
//
// As the refinement (refine.hpp): a fixed order of operations, no libm but sqrtf, blocked sums,
// no heap; step() visits a bounded number of samples, so the board keeps answering between
// slices and the host replays it bit for bit.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::core {

// The genes the vertical fit determines.
inline constexpr uint16_t kVerticalGenes = (1u << kDx2) | (1u << kK20) | (1u << kK21);
// The model after it: the reduced model and the vertical genes (k22 fixed at 0).
inline constexpr uint16_t kYawVerticalGenes = kYawGenes | kVerticalGenes;
// sin 89°: beyond it the horizontal field, and with it the heading, is gone.
inline constexpr float kMaxSinInclination = 0.99984770f;
inline constexpr uint32_t kVerticalPasses = 16;
// The dip's weight in the joint stage: the dip residual three times the magnitude's, the best of
// 0.09, 1, 9 and 100 on the yaw-only benches (as est::fit_yaw_joint's default).
inline constexpr float kJointDipWeight = 9.0f;
// Genes the joint stage fits, at most: the vertical fit's model.
inline constexpr int kJointGeneCount = 8;

struct VerticalSettings {
  float sin_inclination = 0.0f;  // of the field at the place, positive below the horizontal
  float accel_tolerance = 0.1f;  // as GaSettings: the samples whose gravity is known
  uint32_t passes = kVerticalPasses;  // over the dataset at most, in each stage
  float joint_weight = kJointDipWeight;  // the dip's weight in stage 2; 0: stage 1 alone
};

// invalid_settings: |sin_inclination| above kMaxSinInclination or not finite, passes 0 or more
// than 100, a negative or non-finite tolerance, joint_weight negative, not finite or above 1e6.
[[nodiscard]] Status validate(const VerticalSettings& s);

struct VerticalResult {
  Genes genes{};          // all but k22 fitted (stage 1's Δx2, k20, k21 alone when
                          // joint_weight is 0, the start's horizontal genes kept); k22 = 0
  uint32_t passes = 0;    // passes made, both stages
  uint32_t joint_passes = 0;  // of which in the joint stage
  uint32_t samples = 0;   // samples with a gravity direction
  float rms = 0.0f;       // sqrt(Σ r² / samples) at genes: the dip's sine misfit
};

class VerticalRun {
 public:
  // From the horizontal genes of `start` (its vertical genes are replaced). The dataset must stay
  // unchanged and alive until finish(). too_few_samples: fewer than 9 samples with a gravity
  // direction (or no accelerometer).
  [[nodiscard]] Status start(const Dataset& data, const Normalisation& norm, const Genes& start,
                             const VerticalSettings& s);

  // Visits up to max_samples samples (at least one block). Returns true once done.
  bool step(uint32_t max_samples);

  [[nodiscard]] bool done() const { return running_ && finished_; }
  // degenerate_data: the normal equations are singular (e.g. a single heading), or a stage did
  // not converge within its passes; not_finite.
  [[nodiscard]] Status finish(VerticalResult& out);
  void cancel() { running_ = false; }

 private:
  static constexpr int kTriangle8 = kJointGeneCount * (kJointGeneCount + 1) / 2;
  struct Sums {
    float h[kTriangle8];     // Σ ∇ρ∇ρᵀ over the stage's genes, lower triangle row by row
    float b[kJointGeneCount];  // Σ ρ∇ρ
    float sse;               // Σ ρ²: the stage's objective
    float dip_sse;           // Σ r², the dip's part unweighted
  };
  void visit(uint32_t i, Sums& into) const;
  void add_block();
  void end_pass();
  void end_stage();
  void end(Status st);

  const Dataset* data_ = nullptr;
  Normalisation norm_{};
  float inv_scale_ = 1.0f;
  VerticalSettings settings_{};
  bool running_ = false;
  bool finished_ = false;
  Status status_ = Status::ok;
  const int* fitted_ = nullptr;  // the stage's genes
  int count_ = 0;                // how many: 3, then 8
  bool joint_ = false;           // stage 2
  Genes genes_{};    // where the pass in progress evaluates
  Coeffs coeffs_{};  // of genes_
  Genes best_{};     // the accepted genes: the lowest objective so far in the stage
  float best_sse_ = 0.0f;
  float best_dip_sse_ = 0.0f;
  float step_[kJointGeneCount] = {};
  Sums pass_{};
  Sums block_{};
  uint32_t block_count_ = 0;
  uint32_t next_sample_ = 0;
  uint32_t passes_ = 0;        // in all
  uint32_t stage_passes_ = 0;  // in this stage
  uint32_t joint_passes_ = 0;
  uint32_t samples_ = 0;
  float rms_ = 0.0f;
};

// The run's result after the vertical fit, as GaRun::finish reports one. The fitted vertical
// axis lengthens the corrected field (the sphere fit of level data puts the normalisation's
// centre anywhere along the vertical), so the normalisation's scale is multiplied by the
// corrected field's mean magnitude m over the dataset and Δx divided by it: the same directions,
// of unit mean magnitude again, so the magnitude's residual and the gates keep their meaning.
// Then the fitness over the whole dataset (with the dip statistics as refined_result) and the
// verdict: not_finite, mirror or degenerate from the genes (check_diagonal), and check_solution's
// test that the corrected samples do not collapse towards one direction on the x and y rows
// alone, with the z row the identity's, as on the reduced-model result the GA gave (the joint
// stage moves those rows too). Not on the whole correction: a level board's corrected field
// directions are meant to be a narrow cone about the vertical (half-angle 90° less the
// inclination), while its raw directions about a centre in the plane of its samples are a circle,
// which the test would call every sample corrected to one point. `s` is the run's GA settings
// (its accelerometer term).
[[nodiscard]] Status vertical_result(const Dataset& data, const GaSettings& s,
                                     const VerticalResult& v, GaResult& io);

// The whole fit in one call (host replays, benches, tests): what the board does in slices.
[[nodiscard]] Status fit_vertical(const Dataset& data, const Normalisation& norm,
                                  const Genes& start, const VerticalSettings& s,
                                  VerticalResult& out);

}  // namespace ahrs::core
