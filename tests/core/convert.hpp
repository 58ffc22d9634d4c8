// Test helper: a GA solution (normalised units) converted to the correction of the data divided
// by the field strength, to compare with the truth: with A = I - K_g, centre c and scale s in
// counts, u units per count and field F, (I - K) = A·F/(s·u) and ΔX = A·c/s + ΔX_g.
#pragma once
#include <array>

#include "ahrs/core/ga.hpp"

namespace ahrs::test {

struct Correction {
  double K[3][3];
  double bias[3];
};

inline Correction to_field_units(const core::Genes& g, const core::Normalisation& n, double unit,
                                 double field) {
  const float* s = g.s;
  const double A[3][3] = {{1.0 - s[core::kK00], 0, 0},
                          {-s[core::kK10], 1.0 - s[core::kK11], 0},
                          {-s[core::kK20], -s[core::kK21], 1.0 - s[core::kK22]}};
  Correction out{};
  for (int i = 0; i < 3; ++i) {
    out.bias[i] = s[i];
    for (int j = 0; j < 3; ++j) {
      out.K[i][j] = (i == j ? 1.0 : 0.0) - A[i][j] * field / (n.scale * unit);
      out.bias[i] += A[i][j] * n.centre[j] / n.scale;
    }
  }
  return out;
}

// Largest |error| of the nine parameters against the paper's truth.
inline double max_paper_error(const Correction& c) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    worst = std::max(worst, std::abs(c.bias[i] - 5.0 / 12.0));
    for (int j = 0; j <= i; ++j)
      worst = std::max(worst, std::abs(c.K[i][j] - (i == j ? 1.0 / 6.0 : 0.0)));
  }
  return worst;
}

}  // namespace ahrs::test
