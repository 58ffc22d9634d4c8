// Internal: the population evaluator written once for any vector width. Lane l serves individual
// i + l and runs the scalar sequence of core::coeffs_of() and core::residual() operation for
// operation: the same fused multiply-adds in the same nesting, the unary minus as a sign flip,
// each individual's sum over the samples in order. Each instantiation lives in its own
// translation unit compiled for its instruction set (evaluator_avx2.cpp, evaluator_avx512.cpp)
// and is only called where the CPU has it.
#pragma once
#include <cstdint>

#include "ahrs/core/fitness.hpp"

namespace ahrs::fastga::detail {

// Ops supplies: V (vector of N floats), broadcast(float), fma(a, b, c) = a·b + c fused,
// sqrt(v), load/store of N floats.
template <typename Ops>
void evaluate_lanes(const core::Genes* pop, uint32_t np, const core::Vec3f* x, uint32_t nx,
                    float* fit) {
  using V = typename Ops::V;
  constexpr int N = Ops::N;
  using core::kDx0, core::kDx1, core::kDx2, core::kK00, core::kK10, core::kK11, core::kK20,
      core::kK21, core::kK22;
  uint32_t i = 0;
  for (; i + N <= np; i += N) {
    // core::coeffs_of, lane by lane.
    float lanes[core::kGeneCount][N];
    for (int j = 0; j < core::kGeneCount; ++j)
      for (int l = 0; l < N; ++l) lanes[j][l] = pop[i + l].s[j];
    auto gene = [&](int j) { return Ops::load(lanes[j]); };
    const V one = Ops::broadcast(1.0f);
    const V a00 = Ops::sub(one, gene(kK00));
    const V a10 = Ops::neg(gene(kK10));
    const V a11 = Ops::sub(one, gene(kK11));
    const V a20 = Ops::neg(gene(kK20));
    const V a21 = Ops::neg(gene(kK21));
    const V a22 = Ops::sub(one, gene(kK22));
    const V nb0 = Ops::neg(gene(kDx0));
    const V nb1 = Ops::neg(gene(kDx1));
    const V nb2 = Ops::neg(gene(kDx2));
    V acc = Ops::load(fit + i);
    for (uint32_t s = 0; s < nx; ++s) {
      // core::residual, lane by lane.
      const V dx = Ops::broadcast(x[s].x), dy = Ops::broadcast(x[s].y),
              dz = Ops::broadcast(x[s].z);
      const V cx = Ops::fma(a00, dx, nb0);
      const V cy = Ops::fma(a11, dy, Ops::fma(a10, dx, nb1));
      const V cz = Ops::fma(a22, dz, Ops::fma(a21, dy, Ops::fma(a20, dx, nb2)));
      const V n2 = Ops::fma(cz, cz, Ops::fma(cy, cy, Ops::mul(cx, cx)));
      const V r = Ops::sub(one, Ops::sqrt(n2));
      acc = Ops::fma(r, r, acc);
    }
    Ops::store(fit + i, acc);
  }
  if (i < np) core::evaluate_population_scalar(pop + i, np - i, x, nx, fit + i);
}

void eval_avx512(const core::Genes* pop, uint32_t np, const core::Vec3f* x, uint32_t nx,
                 float* fit);
void eval_avx2(const core::Genes* pop, uint32_t np, const core::Vec3f* x, uint32_t nx,
               float* fit);

}  // namespace ahrs::fastga::detail
