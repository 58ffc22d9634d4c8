// The per-sample sums of the refinement (refine.hpp), private to the core: one pass over the
// dataset gathers them at one set of genes, and finalise_sums turns them into the objective,
// half its gradient and the Gauss-Newton matrix.
#pragma once
#include <cstdint>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/refine.hpp"

namespace ahrs::core::refine_detail {

struct Lower {  // A = I - K
  float a00, a10, a11, a20, a21, a22;
};

inline Lower lower_of(const Coeffs& c) { return Lower{c.a00, c.a10, c.a11, c.a20, c.a21, c.a22}; }

// One sample's share. g == nullptr: F (magnitude only); else F_w with this λ' (g = 0: a sample
// without a gravity direction, which adds its magnitude part only).
void add_sample(RefineSums& s, const Coeffs& cf, const Lower& a, Vec3f n, const Vec3f* g, float ref,
                float lambda);

void add_sums(RefineSums& to, const RefineSums& from);

// The objective, half its gradient and the Gauss-Newton matrix (full 9×9, row-major).
float finalise_sums(const RefineSums& s, float lambda, float* h, float* g);

}  // namespace ahrs::core::refine_detail
