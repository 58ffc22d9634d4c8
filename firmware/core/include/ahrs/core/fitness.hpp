// The fitness, defined once for the whole project:
//   F = Σ (1 - |D_i - K·D_i - ΔX|)²   in float32, over normalised samples
// (the paper prints signed deviations; squared ones are meant). During the search F is taken over
// the generation's random subset, for the final result over the whole dataset.
//
// The one formula, shared by the board and every host path, operation for operation:
//   x = fma(a00, dx, -Δx0)
//   y = fma(a11, dy, fma(a10, dx, -Δx1))
//   z = fma(a22, dz, fma(a21, dy, fma(a20, dx, -Δx2)))          with A = I - K
//   r = 1 - sqrt(fma(z, z, fma(y, y, x·x)));   F = fma(r, r, F)
// fma is the fused multiply-add, exactly rounded by IEEE 754: VFMA.F32 on the Cortex-M4F and
// FMA3 on x86-64, so the bits agree everywhere. It is also the cheapest form on the board (about
// 20 instructions per residual), and the sum of squares cannot round below zero.
//
// The accelerometer term (optional, for data from a vehicle that cannot tumble, where the
// magnitude alone does not determine the calibration): the angle between gravity and the true
// field (the dip) is constant for a still board, so the spread of
//   c = (ĝ · X) / |X|,   ĝ the unit gravity direction, X the corrected field,
// is added:  F = Σ r² + λ·(Σ c² - (Σ c)²/n_g)  over the n_g samples that have a gravity
// direction (ĝ = 0 marks a sample taken while the board moved; it adds nothing to Σ c, Σ c²).
//
// Its noise-weighted form (Accum::weighted; the refinement's objective, refine.hpp), each
// residual divided by its own noise variance up to the common σ², P = AAᵀ, u = X/|X|, c = ĝ·u,
// w = (ĝ - c·u)/|X|:
//   F_w = Σ r²/|Aᵀu|² + λ·(1 - ref²)·(Σ d²/v - (Σ d/v)²/Σ 1/v),   v = |Aᵀw|², d = c - ref,
// whose minimum has no O(σ²) pull towards a smaller A (bench/README.md). 1/v enters as |ĝ|²/v,
// 0 for a sample without a gravity direction, so no sample needs a branch.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"

namespace ahrs::core {

// An individual's genes in the form the formula uses: A = I - K (lower-triangular) and -ΔX.
struct Coeffs {
  float a00, a10, a11, a20, a21, a22;
  float nb0, nb1, nb2;
};

inline Coeffs coeffs_of(const Genes& g) {
  const float* s = g.s;
  return Coeffs{1.0f - s[kK00], -s[kK10], 1.0f - s[kK11], -s[kK20], -s[kK21], 1.0f - s[kK22],
                -s[kDx0],       -s[kDx1], -s[kDx2]};
}

// corrected = A·d - ΔX, in the one order of operations.
inline Vec3f corrected(const Coeffs& c, Vec3f d) {
  const float x = __builtin_fmaf(c.a00, d.x, c.nb0);
  const float y = __builtin_fmaf(c.a11, d.y, __builtin_fmaf(c.a10, d.x, c.nb1));
  const float z =
      __builtin_fmaf(c.a22, d.z, __builtin_fmaf(c.a21, d.y, __builtin_fmaf(c.a20, d.x, c.nb2)));
  return Vec3f{x, y, z};
}

inline float norm2(Vec3f v) {
  return __builtin_fmaf(v.z, v.z, __builtin_fmaf(v.y, v.y, v.x * v.x));
}

// The residual 1 - |A·d - ΔX|.
inline float residual(const Coeffs& c, Vec3f d) {
  return 1.0f - __builtin_sqrtf(norm2(corrected(c, d)));
}

// The dip cosine of one sample: c = (ĝ · X) / |X|. The tiny constant keeps a sample corrected onto
// the origin finite without a branch; it changes no other result.
inline float dip_cosine(Vec3f x, float length, Vec3f g) {
  const float dot = __builtin_fmaf(g.z, x.z, __builtin_fmaf(g.y, x.y, g.x * x.x));
  return dot / (length + 1e-30f);
}

// The dip cosine less a reference, d = c - ref, for a sample with a gravity direction; exactly 0
// for a sample without one (g = 0), as c is. The spread s2 - s1²/n does not depend on ref, but its
// rounding does: c is about sin(dip) (0.94 at 70°), so Σc² over 4096 samples is about 3600 and a
// float spread of it keeps only a few digits, while d is a few hundredths and keeps them all.
// (|g|² of a unit gravity direction is 1 within a rounding; the same for every individual.)
inline float centred_dip(float c, Vec3f g, float ref) {
  const float gg = __builtin_fmaf(g.z, g.z, __builtin_fmaf(g.y, g.y, g.x * g.x));
  return __builtin_fmaf(-ref, gg, c);
}

// One individual's running sums over the samples evaluated so far.
struct Accum {
  float sse;  // Σ r²        acc = fma(r, r, acc)
  float s1;   // Σ d         s1 = s1 + d          (accelerometer term only)
  float s2;   // Σ d²        s2 = fma(d, d, s2)   (accelerometer term only)
  float ref = 0.0f;  // the reference of d = centred_dip(c, g, ref); set by the caller, unchanged
  float t0 = 0.0f;  // Σ 1/v (the weighted form only)
  // The noise-weighted form: sse is Σ r²/q, s1 Σ d/v, s2 Σ d²/v and t0 Σ 1/v; set by the caller,
  // unchanged, the same for every individual of a call.
  bool weighted = false;
};

// |Aᵀv|² for the lower-triangular A = I - K: a noise variance of the weighted form.
inline float at_norm2(const Coeffs& c, Vec3f v) {
  const float p0 = __builtin_fmaf(c.a20, v.z, __builtin_fmaf(c.a10, v.y, c.a00 * v.x));
  const float p1 = __builtin_fmaf(c.a21, v.z, c.a11 * v.y);
  const float p2 = c.a22 * v.z;
  return __builtin_fmaf(p2, p2, __builtin_fmaf(p1, p1, p0 * p0));
}

// One sample into the weighted sums: x the corrected field, len its length, g the gravity
// direction (0: none). The order of operations every evaluator repeats lane by lane. dip is the
// caller's "the dataset has an accelerometer" and only saves work: a g of 0 adds 0 to the dip
// sums either way, so the sums do not depend on it.
inline void add_weighted(const Coeffs& c, Vec3f x, float len, Vec3f g, bool dip, Accum& a) {
  const float inv = 1.0f / (len + 1e-30f);
  const Vec3f u{x.x * inv, x.y * inv, x.z * inv};
  const float r = 1.0f - len;
  a.sse = __builtin_fmaf(r, r / at_norm2(c, u), a.sse);
  if (!dip) return;
  const float cos = dip_cosine(x, len, g);
  const float gg = __builtin_fmaf(g.z, g.z, __builtin_fmaf(g.y, g.y, g.x * g.x));
  const float d = __builtin_fmaf(-a.ref, gg, cos);
  const Vec3f w{__builtin_fmaf(-cos, u.x, g.x) * inv, __builtin_fmaf(-cos, u.y, g.y) * inv,
                __builtin_fmaf(-cos, u.z, g.z) * inv};
  const float iv = gg / (at_norm2(c, w) + 1e-30f);
  a.s1 = __builtin_fmaf(d, iv, a.s1);
  a.s2 = __builtin_fmaf(d, d * iv, a.s2);
  a.t0 = a.t0 + iv;
}

// The fitness from the sums: sse + weight·(s2 - s1²/n_gravity); just sse without the term. The
// weighted form: sse + weight·(1 - ref²)·(s2 - s1²/t0).
inline float combined_fitness(const Accum& a, uint32_t n_gravity, float weight) {
  if (!(weight > 0.0f) || n_gravity == 0) return a.sse;
  if (a.weighted) {
    if (!(a.t0 > 0.0f)) return a.sse;
    const float spread = a.s2 - (a.s1 * a.s1) / a.t0;
    return __builtin_fmaf(weight * __builtin_fmaf(-a.ref, a.ref, 1.0f), spread, a.sse);
  }
  const float spread = a.s2 - (a.s1 * a.s1) / static_cast<float>(n_gravity);
  return __builtin_fmaf(weight, spread, a.sse);
}

// Adds, for every individual i, the sums over the samples (field[s], gravity[s]) in sample order
// to acc[i]; gravity == nullptr evaluates the magnitude term only (s1, s2 untouched). Continuing
// from the sums passed in lets a long dataset be evaluated in chunks with the same result as in
// one pass. Host fast paths (daemon/fastga) implement the same signature and must give
// bit-identical results: every vector lane performs exactly the scalar sequence of operations.
using PopulationEvaluator = void (*)(const Genes* population, uint32_t count_population,
                                     const Vec3f* field, const Vec3f* gravity,
                                     uint32_t count_samples, Accum* acc);

void evaluate_population_scalar(const Genes* population, uint32_t count_population,
                                const Vec3f* field, const Vec3f* gravity, uint32_t count_samples,
                                Accum* acc);

// Every sample of a dataset normalised, in the one way the GA computes it (for host paths that
// precompute them once instead of per generation). out must hold data.count entries.
void dataset_normalised(const Dataset& data, const Normalisation& norm, Vec3f* out);

// The unit gravity direction of sample i: the accelerometer reading scaled to g, divided by its
// length; zero when the dataset has no accelerometer or the length is more than `tolerance` g
// away from 1 g (the board was accelerating, so the reading is not gravity). Samples whose
// accelerometer counts are all zero are excluded too: the board stores them so for samples taken
// while it turned fast (gyro rate above its limit).
Vec3f gravity_direction(const Dataset& data, uint32_t i, float tolerance);

// Every sample's gravity direction; returns how many are non-zero. out holds data.count entries.
uint32_t dataset_gravity(const Dataset& data, float tolerance, Vec3f* out);

// Fitness of one individual over the whole dataset.
struct FitnessSummary {
  float sse;       // Σ (1 - |X|)²
  float rms;       // sqrt(sse / n)
  float mean_abs;  // Σ |1 - |X|| / n
  uint32_t count;  // n
  // The accelerometer term (zeros without one): the dip cosine's mean and standard deviation over
  // the samples with a gravity direction, their count, and the combined fitness.
  float dip_mean;
  float dip_spread;
  uint32_t dip_count;
  float total;  // sse + weight·(Σc² - (Σc)²/n_g), or the weighted form: what the GA minimised
};

// Magnitude term only (and dip statistics if tolerance > 0 and the dataset has an accelerometer;
// `weight` only enters `total`).
// The dip sums are centred on the dip cosine of the first sample with a gravity direction.
FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm,
                               float dip_weight = 0.0f, float accel_tolerance = 0.0f);

// The same with the dip sums centred on dip_ref (Accum::ref): the GA's own whole-dataset sums.
// weighted: `total` is the noise-weighted form's (the rest is the same).
FitnessSummary dataset_fitness_centred(const Genes& g, const Dataset& data,
                                       const Normalisation& norm, float dip_weight,
                                       float accel_tolerance, float dip_ref,
                                       bool weighted = false);

}  // namespace ahrs::core
