// The sums of refine_sums.hpp. Derivatives, per sample, with e = A·n - ΔX, ρ = |e|, u = e/ρ:
// a scalar φ(e, A) has ∂φ/∂Δx_j = -a_j and ∂φ/∂k_ij = -a_i·n_j - B_ij, a = ∂φ/∂e, B = ∂φ/∂A
// (∂e/∂Δx = -I, ∂e_i/∂k_ij = -n_j, ∂A_ij/∂k_ij = -1). With t = Aᵀu, s = Aᵀw, P = AAᵀ:
//   r = 1 - ρ:      a = -u,                                          B = 0
//   c = ĝ·u:        a = w = (ĝ - c·u)/ρ,                             B = 0
//   q = uᵀPu = |t|²: a = 2(Pu - q·u)/ρ,                              B = 2·u ⊗ t
//   v = wᵀPw = |s|²: a = (2/ρ)(-(tᵀs)·w - (c/ρ)(Pw - (tᵀs)·u) - v·u), B = 2·w ⊗ s
// Half the gradient of F_w: Σ (r/q)∇r - (r²/2q²)∇q for the magnitude, and for the dip
// λ'·Σ (d - m)∇c/v - (d - m)²∇v/2v² (the ∂m terms cancel, m being the weighted mean), gathered
// in three vectors (the header) so the data are passed once per trial. The Gauss-Newton matrix
// holds the weights: Σ ∇r∇rᵀ/q + λ'·(Σ ∇c∇cᵀ/v - (Σ∇c/v)(Σ∇c/v)ᵀ/Σ(1/v)).
//
// What makes the pass cheap: every gene vector is a linear function of its (a, B), so a sum of
// several scalars' gene vectors with per-sample weights is built once from the weighted sum of
// their a and B, and added to its accumulator once. And ∇r and ∇c have B = 0, so their entries
// are x_i·z_k with z = (1, n) (gene Δx_i ↔ (i, 0), k_ij ↔ (i, j + 1)): the matrix's entry for
// genes (i, k), (i', k') is M_ii'·z_k·z_k', M = u·uᵀ/q + λ'·w·wᵀ/v a 3×3 per sample, one product
// per entry.
#include "refine_sums.hpp"

#include <cstddef>
#include <utility>

namespace ahrs::core::refine_detail {
namespace {

constexpr int kRowOf[kGeneCount] = {0, 1, 2, 0, 1, 1, 2, 2, 2};  // i of gene (i, k)
constexpr int kZOf[kGeneCount] = {0, 0, 0, 1, 1, 2, 1, 2, 3};    // k of gene (i, k)

constexpr int sym(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i; }

struct TriangleIndex {
  int m[kTriangle];  // index into M's 6 entries
  int z[kTriangle];  // index into z·zᵀ's 10 entries
};

constexpr TriangleIndex triangle_index() {
  TriangleIndex t{};
  int k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    for (int j = 0; j <= i; ++j, ++k) {
      t.m[k] = sym(kRowOf[i], kRowOf[j]);
      t.z[k] = sym(kZOf[i], kZOf[j]);
    }
  return t;
}

constexpr TriangleIndex kTri = triangle_index();

// acc[k] += M[m(k)]·Z[z(k)] over the 45 entries, unrolled so M and Z stay in registers.
template <std::size_t... K>
inline void triangle_update(float* acc, const float* m, const float* z,
                            std::index_sequence<K...>) {
  ((acc[K] = acc[K] + m[kTri.m[K]] * z[kTri.z[K]]), ...);
}

void add_matrix(float* acc, const float (&m)[6], Vec3f n) {
  const float z[10] = {1.0f,      n.x,       n.x * n.x, n.y,       n.y * n.x,
                       n.y * n.y, n.z,       n.z * n.x, n.z * n.y, n.z * n.z};
  triangle_update(acc, m, z, std::make_index_sequence<kTriangle>{});
}

// m = x·xᵀ·wx (+ y·yᵀ·wy), lower triangle of the 3×3.
void outer(float (&m)[6], Vec3f x, float wx) {
  const Vec3f xw{x.x * wx, x.y * wx, x.z * wx};
  m[0] = xw.x * x.x;
  m[1] = xw.y * x.x;
  m[2] = xw.y * x.y;
  m[3] = xw.z * x.x;
  m[4] = xw.z * x.y;
  m[5] = xw.z * x.z;
}

void add_outer(float (&m)[6], Vec3f y, float wy) {
  const Vec3f yw{y.x * wy, y.y * wy, y.z * wy};
  m[0] = m[0] + yw.x * y.x;
  m[1] = m[1] + yw.y * y.x;
  m[2] = m[2] + yw.y * y.y;
  m[3] = m[3] + yw.z * y.x;
  m[4] = m[4] + yw.z * y.y;
  m[5] = m[5] + yw.z * y.z;
}

// acc += the gene vector of a scalar with ∂/∂e = a and ∂/∂A = b ⊗ t (header comment).
void add_gene(float* acc, Vec3f a, Vec3f n) {
  acc[kDx0] = acc[kDx0] - a.x;
  acc[kDx1] = acc[kDx1] - a.y;
  acc[kDx2] = acc[kDx2] - a.z;
  acc[kK00] = acc[kK00] - a.x * n.x;
  acc[kK10] = acc[kK10] - a.y * n.x;
  acc[kK11] = acc[kK11] - a.y * n.y;
  acc[kK20] = acc[kK20] - a.z * n.x;
  acc[kK21] = acc[kK21] - a.z * n.y;
  acc[kK22] = acc[kK22] - a.z * n.z;
}

void add_gene(float* acc, Vec3f a, Vec3f n, Vec3f b, Vec3f t) {
  acc[kDx0] = acc[kDx0] - a.x;
  acc[kDx1] = acc[kDx1] - a.y;
  acc[kDx2] = acc[kDx2] - a.z;
  acc[kK00] = acc[kK00] - (a.x * n.x + b.x * t.x);
  acc[kK10] = acc[kK10] - (a.y * n.x + b.y * t.x);
  acc[kK11] = acc[kK11] - (a.y * n.y + b.y * t.y);
  acc[kK20] = acc[kK20] - (a.z * n.x + b.z * t.x);
  acc[kK21] = acc[kK21] - (a.z * n.y + b.z * t.y);
  acc[kK22] = acc[kK22] - (a.z * n.z + b.z * t.z);
}

Vec3f scaled(Vec3f x, float k) { return Vec3f{x.x * k, x.y * k, x.z * k}; }
Vec3f plus(Vec3f x, Vec3f y) { return Vec3f{x.x + y.x, x.y + y.y, x.z + y.z}; }

Vec3f a_transpose(const Lower& a, Vec3f x) {
  return Vec3f{(a.a00 * x.x + a.a10 * x.y) + a.a20 * x.z, a.a11 * x.y + a.a21 * x.z, a.a22 * x.z};
}

Vec3f a_times(const Lower& a, Vec3f x) {
  return Vec3f{a.a00 * x.x, a.a10 * x.x + a.a11 * x.y, (a.a20 * x.x + a.a21 * x.y) + a.a22 * x.z};
}

float dot(Vec3f a, Vec3f b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }

// The magnitude part of F_w for one sample, and its per-sample pieces the dip part needs.
struct Magnitude {
  Vec3f u, t;
  float inv_rho, inv_q;
  float m[6];  // u·uᵀ/q
};

// The dip part of one sample with its gravity direction g: adds to s, and λ'·w·wᵀ/v to m.
void add_dip(RefineSums& s, float (&m)[6], const Lower& a, Vec3f n, const Magnitude& mg,
             Vec3f g, float ref, float lambda) {
  const Vec3f u = mg.u;
  const float c = dot(g, u);
  const Vec3f w = scaled(Vec3f{g.x - c * u.x, g.y - c * u.y, g.z - c * u.z}, mg.inv_rho);
  const Vec3f sw = a_transpose(a, w);
  const float v = dot(sw, sw);
  if (!(v > 0.0f)) return;
  const float inv_v = 1.0f / v;
  const Vec3f pw = a_times(a, sw);
  const float ts = dot(mg.t, sw);
  const float k = c * mg.inv_rho;
  const float two = 2.0f * mg.inv_rho;
  const Vec3f av{two * ((-(ts * w.x) - k * (pw.x - ts * u.x)) - v * u.x),
                 two * ((-(ts * w.y) - k * (pw.y - ts * u.y)) - v * u.y),
                 two * ((-(ts * w.z) - k * (pw.z - ts * u.z)) - v * u.z)};
  const float d = c - ref;
  const float dv = d * inv_v;                    // d/v
  const float iv2 = inv_v * inv_v;               // 1/v²
  const float div2 = d * iv2;                    // d/v²
  s.t0 = s.t0 + inv_v;
  s.t1 = s.t1 + dv;
  s.t2 = s.t2 + d * dv;
  // g += λ'·(d/v)∇c - λ'·(d²/2v²)∇v: a = λ'(d/v)·w - λ'(d²/2v²)·av, B = -λ'(d²/v²)·w ⊗ sw
  const float ld2 = lambda * (d * div2);
  add_gene(s.g, plus(scaled(w, lambda * dv), scaled(av, -0.5f * ld2)), n, scaled(w, -ld2), sw);
  // gm += λ'·∇c/v - λ'·(d/v²)∇v: a = λ'/v·w - λ'(d/v²)·av, B = -2λ'(d/v²)·w ⊗ sw
  const float ldv2 = lambda * div2;
  add_gene(s.gm, plus(scaled(w, lambda * inv_v), scaled(av, -ldv2)), n, scaled(w, -2.0f * ldv2),
           sw);
  // gmm += λ'·∇v/v²: a = λ'/v²·av, B = 2λ'/v²·w ⊗ sw
  const float liv2 = lambda * iv2;
  add_gene(s.gmm, scaled(av, liv2), n, scaled(w, 2.0f * liv2), sw);
  add_gene(s.gc, scaled(w, inv_v), n);
  add_outer(m, w, lambda * inv_v);
}

}  // namespace

void add_sample(RefineSums& s, const Coeffs& cf, const Lower& a, Vec3f n, const Vec3f* g,
                float ref, float lambda) {
  const Vec3f x = corrected(cf, n);
  const float rho = __builtin_sqrtf(norm2(x));
  if (!(rho > 0.0f)) return;  // |e| is not differentiable at 0 (as on the host)
  const float r = 1.0f - rho;
  Magnitude mg;
  mg.inv_rho = 1.0f / rho;
  mg.u = scaled(x, mg.inv_rho);
  const Vec3f u = mg.u;
  if (g == nullptr) {  // F: Σ r², ∇r = gene vector of a = -u
    s.f = s.f + r * r;
    add_gene(s.g, scaled(u, -r), n);
    outer(mg.m, u, 1.0f);
    add_matrix(s.h, mg.m, n);
    return;
  }
  mg.t = a_transpose(a, u);
  const float q = dot(mg.t, mg.t);
  if (!(q > 0.0f)) return;
  mg.inv_q = 1.0f / q;
  const Vec3f pu = a_times(a, mg.t);
  const float two = 2.0f * mg.inv_rho;
  const Vec3f aq{two * (pu.x - q * u.x), two * (pu.y - q * u.y), two * (pu.z - q * u.z)};
  const float r2q = (r * r) * mg.inv_q;
  s.f = s.f + r2q;
  // (r/q)∇r - (r²/2q²)∇q: a = -(r/q)·u - (r²/2q²)·aq, B = -(r²/q²)·u ⊗ t
  const float r2q2 = r2q * mg.inv_q;
  add_gene(s.g, plus(scaled(u, -(r * mg.inv_q)), scaled(aq, -0.5f * r2q2)), n,
           scaled(u, -r2q2), mg.t);
  outer(mg.m, u, mg.inv_q);
  if (g->x != 0.0f || g->y != 0.0f || g->z != 0.0f) add_dip(s, mg.m, a, n, mg, *g, ref, lambda);
  add_matrix(s.h, mg.m, n);
}

void add_sums(RefineSums& to, const RefineSums& from) {
  for (int k = 0; k < kTriangle; ++k) to.h[k] = to.h[k] + from.h[k];
  for (int i = 0; i < kGeneCount; ++i) {
    to.g[i] = to.g[i] + from.g[i];
    to.gm[i] = to.gm[i] + from.gm[i];
    to.gmm[i] = to.gmm[i] + from.gmm[i];
    to.gc[i] = to.gc[i] + from.gc[i];
  }
  to.f = to.f + from.f;
  to.t0 = to.t0 + from.t0;
  to.t1 = to.t1 + from.t1;
  to.t2 = to.t2 + from.t2;
}

float finalise_sums(const RefineSums& s, float lambda, float* h, float* g) {
  float f = s.f;
  for (int i = 0; i < kGeneCount; ++i) g[i] = s.g[i];
  int k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    for (int j = 0; j <= i; ++j, ++k) h[i * kGeneCount + j] = h[j * kGeneCount + i] = s.h[k];
  if (!(lambda > 0.0f) || !(s.t0 > 0.0f)) return f;
  const float m = s.t1 / s.t0;
  f = f + lambda * (s.t2 - s.t1 * m);
  const float half_m2 = 0.5f * (m * m);
  for (int i = 0; i < kGeneCount; ++i) g[i] = (g[i] - m * s.gm[i]) - half_m2 * s.gmm[i];
  const float l0 = lambda / s.t0;
  k = 0;
  for (int i = 0; i < kGeneCount; ++i)
    for (int j = 0; j <= i; ++j, ++k) {
      const float e = h[i * kGeneCount + j] - (l0 * s.gc[i]) * s.gc[j];
      h[i * kGeneCount + j] = e;
      h[j * kGeneCount + i] = e;
    }
  return f;
}

}  // namespace ahrs::core::refine_detail
