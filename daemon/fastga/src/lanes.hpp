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

// N individuals' correction, lane l for individual i + l: core::coeffs_of, lane by lane.
template <typename Ops>
struct LaneCoeffs {
  using V = typename Ops::V;
  V a00, a10, a11, a20, a21, a22, nb0, nb1, nb2;

  static LaneCoeffs of(const core::Genes* pop) {
    using core::kDx0, core::kDx1, core::kDx2, core::kK00, core::kK10, core::kK11, core::kK20,
        core::kK21, core::kK22;
    float lanes[core::kGeneCount][Ops::N];
    for (int j = 0; j < core::kGeneCount; ++j)
      for (int l = 0; l < Ops::N; ++l) lanes[j][l] = pop[l].s[j];
    auto gene = [&](int j) { return Ops::load(lanes[j]); };
    const V one = Ops::broadcast(1.0f);
    return {Ops::sub(one, gene(kK00)), Ops::neg(gene(kK10)), Ops::sub(one, gene(kK11)),
            Ops::neg(gene(kK20)),      Ops::neg(gene(kK21)), Ops::sub(one, gene(kK22)),
            Ops::neg(gene(kDx0)),      Ops::neg(gene(kDx1)), Ops::neg(gene(kDx2))};
  }
  // core::corrected of one sample, and its length.
  void correct(const core::Vec3f& s, V& cx, V& cy, V& cz, V& len) const {
    const V dx = Ops::broadcast(s.x), dy = Ops::broadcast(s.y), dz = Ops::broadcast(s.z);
    cx = Ops::fma(a00, dx, nb0);
    cy = Ops::fma(a11, dy, Ops::fma(a10, dx, nb1));
    cz = Ops::fma(a22, dz, Ops::fma(a21, dy, Ops::fma(a20, dx, nb2)));
    len = Ops::sqrt(Ops::fma(cz, cz, Ops::fma(cy, cy, Ops::mul(cx, cx))));
  }
  // core::at_norm2.
  V at_norm2(V vx, V vy, V vz) const {
    const V p0 = Ops::fma(a20, vz, Ops::fma(a10, vy, Ops::mul(a00, vx)));
    const V p1 = Ops::fma(a21, vz, Ops::mul(a11, vy));
    const V p2 = Ops::mul(a22, vz);
    return Ops::fma(p2, p2, Ops::fma(p1, p1, Ops::mul(p0, p0)));
  }
};

// N individuals' sums (core::Accum), lane by lane.
template <typename Ops>
struct LaneSums {
  using V = typename Ops::V;
  V sse, s1, s2, t0, neg_ref;

  static LaneSums load(const core::Accum* acc) {
    float f[5][Ops::N];
    for (int l = 0; l < Ops::N; ++l) {
      f[0][l] = acc[l].sse;
      f[1][l] = acc[l].s1;
      f[2][l] = acc[l].s2;
      f[3][l] = acc[l].t0;
      f[4][l] = acc[l].ref;
    }
    return {Ops::load(f[0]), Ops::load(f[1]), Ops::load(f[2]), Ops::load(f[3]),
            Ops::neg(Ops::load(f[4]))};
  }
  void store(core::Accum* acc) const {
    float f[4][Ops::N];
    Ops::store(f[0], sse);
    Ops::store(f[1], s1);
    Ops::store(f[2], s2);
    Ops::store(f[3], t0);
    for (int l = 0; l < Ops::N; ++l) {
      acc[l].sse = f[0][l];
      acc[l].s1 = f[1][l];
      acc[l].s2 = f[2][l];
      acc[l].t0 = f[3][l];
    }
  }
};

// A sample's gravity direction against its corrected field (cx, cy, cz, of length len), in both
// sums' sequence of operations: the direction broadcast, core::dip_cosine (cos), |g|² (gg) and
// core::centred_dip (d).
template <typename Ops>
struct LaneDip {
  typename Ops::V gx, gy, gz, cos, gg, d;
};
template <typename Ops>
[[gnu::always_inline]] inline LaneDip<Ops> lane_dip(const core::Vec3f& g, typename Ops::V cx,
                                                    typename Ops::V cy, typename Ops::V cz,
                                                    typename Ops::V len, typename Ops::V neg_ref,
                                                    typename Ops::V tiny) {
  LaneDip<Ops> p;
  p.gx = Ops::broadcast(g.x);
  p.gy = Ops::broadcast(g.y);
  p.gz = Ops::broadcast(g.z);
  const typename Ops::V dot = Ops::fma(p.gz, cz, Ops::fma(p.gy, cy, Ops::mul(p.gx, cx)));
  p.cos = Ops::div(dot, Ops::add(len, tiny));
  p.gg = Ops::fma(p.gz, p.gz, Ops::fma(p.gy, p.gy, Ops::mul(p.gx, p.gx)));
  p.d = Ops::fma(neg_ref, p.gg, p.cos);
  return p;
}

// The samples into the plain sums: core::residual and core::centred_dip.
template <typename Ops>
void add_plain_lanes(const LaneCoeffs<Ops>& c, const core::Vec3f* x, const core::Vec3f* g,
                     uint32_t nx, LaneSums<Ops>& a) {
  using V = typename Ops::V;
  const V one = Ops::broadcast(1.0f);
  const V tiny = Ops::broadcast(1e-30f);
  for (uint32_t s = 0; s < nx; ++s) {
    V cx, cy, cz, len;
    c.correct(x[s], cx, cy, cz, len);
    const V r = Ops::sub(one, len);
    a.sse = Ops::fma(r, r, a.sse);
    if (g == nullptr) continue;
    const LaneDip<Ops> p = lane_dip<Ops>(g[s], cx, cy, cz, len, a.neg_ref, tiny);
    a.s1 = Ops::add(a.s1, p.d);
    a.s2 = Ops::fma(p.d, p.d, a.s2);
  }
}

// The samples into the noise-weighted sums: core::add_weighted.
template <typename Ops>
void add_weighted_lanes(const LaneCoeffs<Ops>& c, const core::Vec3f* x, const core::Vec3f* g,
                        uint32_t nx, LaneSums<Ops>& a) {
  using V = typename Ops::V;
  const V one = Ops::broadcast(1.0f);
  const V tiny = Ops::broadcast(1e-30f);
  for (uint32_t s = 0; s < nx; ++s) {
    V cx, cy, cz, len;
    c.correct(x[s], cx, cy, cz, len);
    const V inv = Ops::div(one, Ops::add(len, tiny));
    const V ux = Ops::mul(cx, inv), uy = Ops::mul(cy, inv), uz = Ops::mul(cz, inv);
    const V r = Ops::sub(one, len);
    a.sse = Ops::fma(r, Ops::div(r, c.at_norm2(ux, uy, uz)), a.sse);
    if (g == nullptr) continue;
    const LaneDip<Ops> p = lane_dip<Ops>(g[s], cx, cy, cz, len, a.neg_ref, tiny);
    const V nc = Ops::neg(p.cos);
    const V wx = Ops::mul(Ops::fma(nc, ux, p.gx), inv), wy = Ops::mul(Ops::fma(nc, uy, p.gy), inv),
            wz = Ops::mul(Ops::fma(nc, uz, p.gz), inv);
    const V iv = Ops::div(p.gg, Ops::add(c.at_norm2(wx, wy, wz), tiny));
    a.s1 = Ops::fma(p.d, iv, a.s1);
    a.s2 = Ops::fma(p.d, Ops::mul(p.d, iv), a.s2);
    a.t0 = Ops::add(a.t0, iv);
  }
}

template <typename Ops>
void evaluate_lanes(const core::Genes* pop, uint32_t np, const core::Vec3f* x,
                    const core::Vec3f* g, uint32_t nx, core::Accum* acc) {
  constexpr int N = Ops::N;
  uint32_t i = 0;
  for (; i + N <= np; i += N) {
    const LaneCoeffs<Ops> c = LaneCoeffs<Ops>::of(pop + i);
    LaneSums<Ops> a = LaneSums<Ops>::load(acc + i);
    // The weighted form is the same for the whole population.
    if (acc[i].weighted)
      add_weighted_lanes(c, x, g, nx, a);
    else
      add_plain_lanes(c, x, g, nx, a);
    a.store(acc + i);
  }
  if (i < np) core::evaluate_population_scalar(pop + i, np - i, x, g, nx, acc + i);
}

void eval_avx512(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
                 uint32_t nx, core::Accum* acc);
void eval_avx2(const core::Genes* pop, uint32_t np, const core::Vec3f* x, const core::Vec3f* g,
               uint32_t nx, core::Accum* acc);

}  // namespace ahrs::fastga::detail
