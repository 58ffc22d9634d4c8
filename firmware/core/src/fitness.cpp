#include "ahrs/core/fitness.hpp"

namespace ahrs::core {

void evaluate_population_scalar(const Genes* population, uint32_t count_population,
                                const Vec3f* field, const Vec3f* gravity, uint32_t count_samples,
                                Accum* acc) {
  for (uint32_t i = 0; i < count_population; ++i) {
    // The individual's nine coefficients stay in registers across the sample loop (on the
    // Cortex-M4F too: nine of its 32 single-precision registers).
    const Coeffs c = coeffs_of(population[i]);
    Accum a = acc[i];
    if (gravity == nullptr && !a.weighted) {
      for (const Vec3f* p = field; p != field + count_samples; ++p) {
        // Field by field: copying the struct whole makes GCC bounce it through the stack.
        const float r = residual(c, Vec3f{p->x, p->y, p->z});
        a.sse = __builtin_fmaf(r, r, a.sse);
      }
    } else if (a.weighted) {
      for (uint32_t s = 0; s < count_samples; ++s) {
        const Vec3f x = corrected(c, Vec3f{field[s].x, field[s].y, field[s].z});
        const float len = __builtin_sqrtf(norm2(x));
        const Vec3f g = gravity ? Vec3f{gravity[s].x, gravity[s].y, gravity[s].z} : Vec3f{0, 0, 0};
        add_weighted(c, x, len, g, gravity != nullptr, a);
      }
    } else {
      for (uint32_t s = 0; s < count_samples; ++s) {
        const Vec3f x = corrected(c, Vec3f{field[s].x, field[s].y, field[s].z});
        const float len = __builtin_sqrtf(norm2(x));
        const float r = 1.0f - len;
        a.sse = __builtin_fmaf(r, r, a.sse);
        const Vec3f g{gravity[s].x, gravity[s].y, gravity[s].z};
        const float dip = centred_dip(dip_cosine(x, len, g), g, a.ref);
        a.s1 = a.s1 + dip;
        a.s2 = __builtin_fmaf(dip, dip, a.s2);
      }
    }
    acc[i] = a;
  }
}

void dataset_normalised(const Dataset& data, const Normalisation& norm, Vec3f* out) {
  const float inv_scale = 1.0f / norm.scale;
  for (uint32_t s = 0; s < data.count; ++s) out[s] = normalised(norm, inv_scale, data.samples[s]);
}

Vec3f gravity_direction(const Dataset& data, uint32_t i, float tolerance) {
  const RawSample& s = data.samples[i];
  if (!(data.acc_scale > 0.0f) || (s.acc[0] == 0 && s.acc[1] == 0 && s.acc[2] == 0))
    return Vec3f{0.0f, 0.0f, 0.0f};
  const Vec3f a{static_cast<float>(s.acc[0]) * data.acc_scale,
                static_cast<float>(s.acc[1]) * data.acc_scale,
                static_cast<float>(s.acc[2]) * data.acc_scale};
  const float len = __builtin_sqrtf(norm2(a));
  const float off = len - 1.0f;
  if (!(off <= tolerance && -off <= tolerance)) return Vec3f{0.0f, 0.0f, 0.0f};
  const float inv = 1.0f / len;
  return Vec3f{a.x * inv, a.y * inv, a.z * inv};
}

uint32_t dataset_gravity(const Dataset& data, float tolerance, Vec3f* out) {
  uint32_t n = 0;
  for (uint32_t s = 0; s < data.count; ++s) {
    out[s] = gravity_direction(data, s, tolerance);
    n += (out[s].x != 0.0f || out[s].y != 0.0f || out[s].z != 0.0f) ? 1u : 0u;
  }
  return n;
}

FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm,
                               float dip_weight, float accel_tolerance) {
  // The reference: the dip cosine of the first sample with a gravity direction.
  float ref = 0.0f;
  if (accel_tolerance > 0.0f && data.acc_scale > 0.0f) {
    const Coeffs c = coeffs_of(g);
    const float inv_scale = 1.0f / norm.scale;
    for (uint32_t s = 0; s < data.count; ++s) {
      const Vec3f gdir = gravity_direction(data, s, accel_tolerance);
      if (gdir.x == 0.0f && gdir.y == 0.0f && gdir.z == 0.0f) continue;
      const Vec3f x = corrected(c, normalised(norm, inv_scale, data.samples[s]));
      ref = dip_cosine(x, __builtin_sqrtf(norm2(x)), gdir);
      break;
    }
  }
  return dataset_fitness_centred(g, data, norm, dip_weight, accel_tolerance, ref);
}

FitnessSummary dataset_fitness_centred(const Genes& g, const Dataset& data,
                                       const Normalisation& norm, float dip_weight,
                                       float accel_tolerance, float dip_ref, bool weighted) {
  const Coeffs c = coeffs_of(g);
  const float inv_scale = 1.0f / norm.scale;
  const bool dip = accel_tolerance > 0.0f && data.acc_scale > 0.0f;
  Accum a{0.0f, 0.0f, 0.0f, dip_ref};
  Accum wa{0.0f, 0.0f, 0.0f, dip_ref};  // the weighted form's sums, for `total`
  wa.weighted = true;
  float sum_abs = 0.0f;
  uint32_t n_gravity = 0;
  for (uint32_t s = 0; s < data.count; ++s) {
    // Exactly the evaluator's sequence, so `sse` and `total` equal what the GA computed.
    const Vec3f x = corrected(c, normalised(norm, inv_scale, data.samples[s]));
    const float len = __builtin_sqrtf(norm2(x));
    const float r = 1.0f - len;
    a.sse = __builtin_fmaf(r, r, a.sse);
    sum_abs = sum_abs + (r < 0.0f ? -r : r);
    const Vec3f gdir = dip ? gravity_direction(data, s, accel_tolerance) : Vec3f{0, 0, 0};
    if (dip) {
      const float d = centred_dip(dip_cosine(x, len, gdir), gdir, a.ref);
      a.s1 = a.s1 + d;
      a.s2 = __builtin_fmaf(d, d, a.s2);
      n_gravity += (gdir.x != 0.0f || gdir.y != 0.0f || gdir.z != 0.0f) ? 1u : 0u;
    }
    if (weighted) add_weighted(c, x, len, gdir, dip, wa);
  }
  FitnessSummary out{};
  out.count = data.count;
  if (data.count == 0) return out;
  const float n = static_cast<float>(data.count);  // exact: count <= 4096
  out.sse = a.sse;
  out.rms = __builtin_sqrtf(a.sse / n);
  out.mean_abs = sum_abs / n;
  out.dip_count = n_gravity;
  out.total = combined_fitness(weighted ? wa : a, n_gravity, dip_weight);
  if (n_gravity > 0) {
    const float ng = static_cast<float>(n_gravity);
    out.dip_mean = a.ref + a.s1 / ng;
    const float var = (a.s2 - (a.s1 * a.s1) / ng) / ng;
    out.dip_spread = var > 0.0f ? __builtin_sqrtf(var) : 0.0f;
  }
  return out;
}

}  // namespace ahrs::core
