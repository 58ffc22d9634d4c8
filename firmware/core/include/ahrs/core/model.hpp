// The magnetometer error model of the paper (section 3):
//   corrected = D - K·D - ΔX,   K lower-triangular,
// with the GA solution vector S = {Δx0, Δx1, Δx2, k00, k10, k11, k20, k21, k22}.
// K and ΔX are correction parameters: what the fit returns, applied to a measurement D.
#pragma once
#include <cstdint>

namespace ahrs::core {

inline constexpr int kGeneCount = 9;

// A gene mask with every gene fitted: bit i = gene i below (GaSettings::gene_mask, the gates'
// and the estimators' masks). The protocol has its own, equal (static_assert in firmware/app).
inline constexpr uint16_t kAllGenes = (1u << kGeneCount) - 1u;

// Gene indices in the paper's order.
enum Gene : int { kDx0 = 0, kDx1, kDx2, kK00, kK10, kK11, kK20, kK21, kK22 };

// The genes' names, by index, as every report, record and message spells them.
inline constexpr const char* kGeneNames[kGeneCount] = {"dx0", "dx1", "dx2", "k00", "k10",
                                                       "k11", "k20", "k21", "k22"};

// The yaw-only reduced model: horizontal hard iron Δx0, Δx1 and the 2×2 soft iron k00, k10, k11
// (k01 = 0 as K is lower triangular), what a board that can only yaw determines; the vertical
// genes stay 0.
inline constexpr uint16_t kYawGenes =
    (1u << kDx0) | (1u << kDx1) | (1u << kK00) | (1u << kK10) | (1u << kK11);

// A float that is neither NaN nor ±infinity (no libm: the same test on every target). The
// protocol library, which depends on nothing but libc, has the same test for what it decodes.
constexpr bool finite(float v) { return v == v && v <= 3.40282347e38f && v >= -3.40282347e38f; }

struct Vec3f {
  float x, y, z;
};

struct Genes {
  float s[kGeneCount];
};

// The model evaluated plainly (separate products and sums), as a reference for tests and tools.
// The GA's own evaluation, with fused multiply-adds in a fixed order, is in fitness.hpp.
inline Vec3f correct(const Genes& g, Vec3f d) {
  const float* s = g.s;
  return Vec3f{
      (1.0f - s[kK00]) * d.x - s[kDx0],
      (-s[kK10] * d.x + (1.0f - s[kK11]) * d.y) - s[kDx1],
      ((-s[kK20] * d.x - s[kK21] * d.y) + (1.0f - s[kK22]) * d.z) - s[kDx2],
  };
}

}  // namespace ahrs::core
