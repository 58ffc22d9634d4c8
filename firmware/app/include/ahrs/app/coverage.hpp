// Live coverage of the sphere of field directions while a dataset is collected, so the
// technician (and coverage_target) knows when the board has been turned enough.
//
// The centre of the field sphere is unknown until the fit, and the bounding box of a partial
// manoeuvre puts it far off (a polar cap has its box centre inside the cap, so every direction
// looks covered). So a running linear least-squares sphere fit, |m|² = 2·c·m + d, is kept in
// double (10 sums, O(1) per sample) and solved at each refresh; directions from that centre are
// binned into 4 bands of equal z (equal area, Archimedes) × 8 sectors of 45°: 32 cells.
// Issue 9's coverage measure and per-parameter conditioning go here as well.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"

namespace ahrs::app {

inline constexpr uint32_t kCoverageCells = 32;

class CoverageMeter {
 public:
  void reset();
  void add(const int16_t mag[3]);  // O(1): updates the fit's sums
  // Re-bins all samples of `data` around the current centre (O(n)): call now and then.
  void refresh(const ahrs::core::Dataset& data);
  float coverage() const;  // share of cells hit at the last refresh, 0..1
  uint32_t cells() const { return cells_; }

 private:
  bool centre(double c[3]) const;

  int32_t origin_[3] = {0, 0, 0};  // first sample: keeps the sums well conditioned
  double s_[4][4] = {};            // Σ uᵢuⱼ with u = (x, y, z, 1), relative to origin_
  double r_[4] = {};               // Σ uᵢ·|m|²
  uint32_t n_ = 0;
  uint32_t cells_ = 0;             // bitmap, kCoverageCells bits
};

}  // namespace ahrs::app
