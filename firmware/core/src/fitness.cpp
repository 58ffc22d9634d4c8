#include "ahrs/core/fitness.hpp"

#include <math.h>

namespace ahrs::core {

QuadForm quad_form(const Genes& g) {
  const float* s = g.s;
  // A = I - K (lower-triangular), b = ΔX.
  const float a00 = 1.0f - s[kK00];
  const float a10 = -s[kK10];
  const float a11 = 1.0f - s[kK11];
  const float a20 = -s[kK20];
  const float a21 = -s[kK21];
  const float a22 = 1.0f - s[kK22];
  const float b0 = s[kDx0], b1 = s[kDx1], b2 = s[kDx2];
  // M = AᵀA, v = Aᵀb.
  const float m00 = (a00 * a00 + a10 * a10) + a20 * a20;
  const float m11 = a11 * a11 + a21 * a21;
  const float m22 = a22 * a22;
  const float m01 = a10 * a11 + a20 * a21;
  const float m02 = a20 * a22;
  const float m12 = a21 * a22;
  const float v0 = (a00 * b0 + a10 * b1) + a20 * b2;
  const float v1 = a11 * b1 + a21 * b2;
  const float v2 = a22 * b2;
  QuadForm q;
  q.w[0] = m00;
  q.w[1] = m11;
  q.w[2] = m22;
  q.w[3] = 2.0f * m01;
  q.w[4] = 2.0f * m02;
  q.w[5] = 2.0f * m12;
  q.w[6] = -2.0f * v0;
  q.w[7] = -2.0f * v1;
  q.w[8] = -2.0f * v2;
  q.c = (b0 * b0 + b1 * b1) + b2 * b2;
  return q;
}

void set_form(PopulationForms& p, uint32_t individual, const QuadForm& q) {
  for (int j = 0; j < kFeatureCount; ++j) p.row[j][individual] = q.w[j];
  p.row[kFeatureCount][individual] = q.c;
}

void fitness_kernel_scalar(const PopulationForms& forms, uint32_t population,
                           const Features* features, uint32_t count, float* fitness) {
  for (uint32_t i = 0; i < population; ++i) {
    // The individual's ten coefficients stay in registers across the sample loop (on the
    // Cortex-M4F too: ten of its 32 single-precision registers).
    QuadForm q;
    for (int j = 0; j < kFeatureCount; ++j) q.w[j] = forms.row[j][i];
    q.c = forms.row[kFeatureCount][i];
    float acc = fitness[i];
    for (uint32_t s = 0; s < count; ++s) {
      const float r = residual(q, features[s]);
      acc = acc + r * r;
    }
    fitness[i] = acc;
  }
}

FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm) {
  const QuadForm q = quad_form(g);
  const float inv_scale = 1.0f / norm.scale;
  float sse = 0.0f;
  float sum_abs = 0.0f;
  for (uint32_t s = 0; s < data.count; ++s) {
    const float r = residual(q, features_of(normalised(norm, inv_scale, data.samples[s])));
    sse = sse + r * r;
    sum_abs = sum_abs + (r < 0.0f ? -r : r);
  }
  FitnessSummary out{};
  out.count = data.count;
  if (data.count == 0) return out;
  const float n = static_cast<float>(data.count);  // exact: count <= 4096
  out.sse = sse;
  out.rms = sqrtf(sse / n);
  out.mean_abs = sum_abs / n;
  return out;
}

}  // namespace ahrs::core
