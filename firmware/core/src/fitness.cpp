#include "ahrs/core/fitness.hpp"

namespace ahrs::core {

void evaluate_population_scalar(const Genes* population, uint32_t count_population,
                                const Vec3f* samples, uint32_t count_samples, float* fitness) {
  for (uint32_t i = 0; i < count_population; ++i) {
    // The individual's nine coefficients stay in registers across the sample loop (on the
    // Cortex-M4F too: nine of its 32 single-precision registers).
    const Coeffs c = coeffs_of(population[i]);
    float acc = fitness[i];
    for (const Vec3f* p = samples; p != samples + count_samples; ++p) {
      // Field by field: copying the struct whole makes GCC bounce it through the stack.
      const float r = residual(c, Vec3f{p->x, p->y, p->z});
      acc = __builtin_fmaf(r, r, acc);
    }
    fitness[i] = acc;
  }
}

void dataset_normalised(const Dataset& data, const Normalisation& norm, Vec3f* out) {
  const float inv_scale = 1.0f / norm.scale;
  for (uint32_t s = 0; s < data.count; ++s) out[s] = normalised(norm, inv_scale, data.samples[s]);
}

FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm) {
  const Coeffs c = coeffs_of(g);
  const float inv_scale = 1.0f / norm.scale;
  float sse = 0.0f;
  float sum_abs = 0.0f;
  for (uint32_t s = 0; s < data.count; ++s) {
    const float r = residual(c, normalised(norm, inv_scale, data.samples[s]));
    sse = __builtin_fmaf(r, r, sse);
    sum_abs = sum_abs + (r < 0.0f ? -r : r);
  }
  FitnessSummary out{};
  out.count = data.count;
  if (data.count == 0) return out;
  const float n = static_cast<float>(data.count);  // exact: count <= 4096
  out.sse = sse;
  out.rms = __builtin_sqrtf(sse / n);
  out.mean_abs = sum_abs / n;
  return out;
}

}  // namespace ahrs::core
