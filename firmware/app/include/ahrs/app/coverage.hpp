// Coverage of the sphere of field directions while a dataset is collected, so the technician
// (and coverage_target) knows when the board has been turned enough.
//
// The figure reported (cal_progress.coverage, cal_result.coverage) is the quality gates' own
// measure (gate_coverage below): the run's normalisation of the samples so far, the cells around
// its centre, the determination of every gene the run fits and the field radius, by the very
// gates the result must pass (core::check_coverage: those two of check_gates alone). So the
// figure cannot read full while the gates would refuse for coverage, nor for a board held still:
// its noise alone fills every cell around a sphere of a few counts, which the field_radius gate
// refuses. Collection stops on coverage_target only
// when both gates would pass. Cost: O(n) in double per judgement (the sphere fit and up to three
// determinations), at every 1 % of the collection.
//
// CoverageMeter below serves sample acceptance (cal_start.min_angle_deg). The centre of the
// field sphere is unknown until the fit, and the bounding box of a partial manoeuvre puts it far
// off (a polar cap has its box centre inside the cap). So a running linear least-squares sphere
// fit, |m|² = 2·c·m + d, is kept in double (10 sums, O(1) per sample) and solved at each
// refresh; directions from that centre are binned into the calibration core's 32 equal-area
// cells (ahrs/core/quality.hpp).
//
// Sample acceptance needs that centre: a new sample is kept only if its direction from the
// centre is at least the angle away from every sample kept so far. Cost: one dot product per
// kept sample (at most the 4096 of the dataset, no square root: ~50 k float operations, under
// 1 ms on the Cortex-M4F), no extra memory. Until the first centre exists (the first refresh
// with 4 or more samples) every sample is kept.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/quality.hpp"

namespace ahrs::app {

inline constexpr uint32_t kCoverageCells = ahrs::core::kCoverageCells;

// The coverage figure of a gate verdict: the share of cells hit, times the share of the fitted
// genes the samples determine, and 0 when the field_radius gate failed (the samples are no
// sphere of an Earth field around that centre, e.g. a board held still, whose noise makes a
// sphere of a few counts). It equals the cells' share exactly when every fitted gene is
// determined, which with enough cells is when the coverage gate passes.
float coverage_figure(const ahrs::core::QualityFigures& f, uint32_t reasons);

struct CoverageVerdict {
  float figure = 0.0f;   // coverage_figure of the gate's verdict
  bool passes = false;   // the coverage and field_radius gates pass
};

// The coverage and field_radius gates (check_coverage with the board's limits and the run's
// accelerometer term) on solution g fitting gene_mask: what can be judged of the samples before
// the fit.
CoverageVerdict gate_coverage(const ahrs::core::Genes& g, uint16_t gene_mask,
                              const ahrs::core::Dataset& data, const ahrs::core::Normalisation& n,
                              const ahrs::core::GaSettings& s);

// The same on samples still being collected, before any fit: normalised as the run will
// normalise them (field_counts > 0: that field strength, else the sphere fit), the model the
// run will fit (gene_mask 0: chosen by coverage, as after collection), at g = 0. Nothing passes
// while the samples cannot be normalised.
CoverageVerdict live_coverage(const ahrs::core::Dataset& data, float field_counts,
                              uint16_t gene_mask, const ahrs::core::GaSettings& s);

class CoverageMeter {
 public:
  void reset();
  void add(const int16_t mag[3]);  // O(1): updates the fit's sums
  // Re-bins all samples of `data` around the current centre (O(n)): call now and then.
  void refresh(const ahrs::core::Dataset& data);
  float coverage() const;  // share of cells hit at the last refresh, 0..1
  uint32_t cells() const { return cells_; }

  // True when `mag` is at least the angle whose cosine is cos_min from every sample of `data`
  // (around the centre of the last refresh); true as well while there is no centre yet.
  bool far_from_kept(const int16_t mag[3], const ahrs::core::Dataset& data, float cos_min) const;

 private:
  bool centre(double c[3]) const;

  int32_t origin_[3] = {0, 0, 0};  // first sample: keeps the sums well conditioned
  double s_[4][4] = {};            // Σ uᵢuⱼ with u = (x, y, z, 1), relative to origin_
  double r_[4] = {};               // Σ uᵢ·|m|²
  uint32_t n_ = 0;
  uint32_t cells_ = 0;             // bitmap, kCoverageCells bits
  float centre_[3] = {0.0f, 0.0f, 0.0f};  // of the last refresh
  bool has_centre_ = false;
};

}  // namespace ahrs::app
