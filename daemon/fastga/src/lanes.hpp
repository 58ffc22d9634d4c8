// Internal: the population evaluator written once for any vector width. Lane l serves individual
// i + l and runs the scalar sequence of core::evaluate_population_scalar() operation for
// operation: the same fused multiply-adds in the same nesting, the unary minus as a sign flip,
// the same division, each individual's sums over the samples in order. Each instantiation lives
// in its own translation unit compiled for its instruction set (evaluator_avx2.cpp,
// evaluator_avx512.cpp) and is only called where the CPU has it.
#pragma once
#include <cstdint>

#include "ahrs/core/fitness.hpp"

namespace ahrs::fastga::detail {

// Ops supplies: V (vector of N floats), broadcast(float), fma(a, b, c) = a·b + c fused, mul,
// add, sub, div, neg (sign flip), sqrt, load/store of N floats.
template <typename Ops>
void evaluate_lanes(const core::Genes* pop, uint32_t np, const core::Vec3f* x,
                    const core::Vec3f* g, uint32_t nx, core::Accum* acc) {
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
    float sums[4][N];
    for (int l = 0; l < N; ++l) {
      sums[0][l] = acc[i + l].sse;
      sums[1][l] = acc[i + l].s1;
      sums[2][l] = acc[i + l].s2;
      sums[3][l] = acc[i + l].ref;
    }
    V sse = Ops::load(sums[0]), s1 = Ops::load(sums[1]), s2 = Ops::load(sums[2]);
    const V neg_ref = Ops::neg(Ops::load(sums[3]));
    const V tiny = Ops::broadcast(1e-30f);
    // The weighted form (the same for the whole population): core::add_weighted.
    const bool weighted = acc[i].weighted;
    float t0_lanes[N];
    for (int l = 0; l < N; ++l) t0_lanes[l] = acc[i + l].t0;
    V t0 = Ops::load(t0_lanes);
    auto at_norm2 = [&](V vx, V vy, V vz) {  // core::at_norm2
      const V p0 = Ops::fma(a20, vz, Ops::fma(a10, vy, Ops::mul(a00, vx)));
      const V p1 = Ops::fma(a21, vz, Ops::mul(a11, vy));
      const V p2 = Ops::mul(a22, vz);
      return Ops::fma(p2, p2, Ops::fma(p1, p1, Ops::mul(p0, p0)));
    };
    for (uint32_t s = 0; weighted && s < nx; ++s) {
      const V dx = Ops::broadcast(x[s].x), dy = Ops::broadcast(x[s].y),
              dz = Ops::broadcast(x[s].z);
      const V cx = Ops::fma(a00, dx, nb0);
      const V cy = Ops::fma(a11, dy, Ops::fma(a10, dx, nb1));
      const V cz = Ops::fma(a22, dz, Ops::fma(a21, dy, Ops::fma(a20, dx, nb2)));
      const V len = Ops::sqrt(Ops::fma(cz, cz, Ops::fma(cy, cy, Ops::mul(cx, cx))));
      const V inv = Ops::div(one, Ops::add(len, tiny));
      const V ux = Ops::mul(cx, inv), uy = Ops::mul(cy, inv), uz = Ops::mul(cz, inv);
      const V r = Ops::sub(one, len);
      sse = Ops::fma(r, Ops::div(r, at_norm2(ux, uy, uz)), sse);
      if (g == nullptr) continue;
      const V gx = Ops::broadcast(g[s].x), gy = Ops::broadcast(g[s].y),
              gz = Ops::broadcast(g[s].z);
      const V dot = Ops::fma(gz, cz, Ops::fma(gy, cy, Ops::mul(gx, cx)));
      const V cos = Ops::div(dot, Ops::add(len, tiny));
      const V gg = Ops::fma(gz, gz, Ops::fma(gy, gy, Ops::mul(gx, gx)));
      const V d = Ops::fma(neg_ref, gg, cos);
      const V nc = Ops::neg(cos);
      const V wx = Ops::mul(Ops::fma(nc, ux, gx), inv), wy = Ops::mul(Ops::fma(nc, uy, gy), inv),
              wz = Ops::mul(Ops::fma(nc, uz, gz), inv);
      const V iv = Ops::div(gg, Ops::add(at_norm2(wx, wy, wz), tiny));
      s1 = Ops::fma(d, iv, s1);
      s2 = Ops::fma(d, Ops::mul(d, iv), s2);
      t0 = Ops::add(t0, iv);
    }
    for (uint32_t s = 0; !weighted && s < nx; ++s) {
      // core::corrected and core::residual, lane by lane.
      const V dx = Ops::broadcast(x[s].x), dy = Ops::broadcast(x[s].y),
              dz = Ops::broadcast(x[s].z);
      const V cx = Ops::fma(a00, dx, nb0);
      const V cy = Ops::fma(a11, dy, Ops::fma(a10, dx, nb1));
      const V cz = Ops::fma(a22, dz, Ops::fma(a21, dy, Ops::fma(a20, dx, nb2)));
      const V len = Ops::sqrt(Ops::fma(cz, cz, Ops::fma(cy, cy, Ops::mul(cx, cx))));
      const V r = Ops::sub(one, len);
      sse = Ops::fma(r, r, sse);
      if (g != nullptr) {
        // core::dip_cosine.
        const V gx = Ops::broadcast(g[s].x), gy = Ops::broadcast(g[s].y),
                gz = Ops::broadcast(g[s].z);
        const V dot = Ops::fma(gz, cz, Ops::fma(gy, cy, Ops::mul(gx, cx)));
        const V cos = Ops::div(dot, Ops::add(len, tiny));
        // core::centred_dip.
        const V gg = Ops::fma(gz, gz, Ops::fma(gy, gy, Ops::mul(gx, gx)));
        const V c = Ops::fma(neg_ref, gg, cos);
        s1 = Ops::add(s1, c);
        s2 = Ops::fma(c, c, s2);
      }
    }
    Ops::store(sums[0], sse);
    Ops::store(sums[1], s1);
    Ops::store(sums[2], s2);
    Ops::store(t0_lanes, t0);
    for (int l = 0; l < N; ++l) {
      acc[i + l].sse = sums[0][l];
      acc[i + l].s1 = sums[1][l];
      acc[i + l].s2 = sums[2][l];
      acc[i + l].t0 = t0_lanes[l];
    }
  }
  if (i < np) core::evaluate_population_scalar(pop + i, np - i, x, g, nx, acc + i);
}

void eval_avx512(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
                 uint32_t nx, core::Accum* acc);
void eval_avx2(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
               uint32_t nx, core::Accum* acc);

}  // namespace ahrs::fastga::detail
