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

// Adds Σ_s residual²(individual i, sample s), in sample order (acc = fma(r, r, acc)), to
// fitness[i] for every individual. Starting from the value passed in lets a long dataset be
// evaluated in chunks with the same result as in one pass. Host fast paths (daemon/fastga)
// implement the same signature and must give bit-identical results: every vector lane performs
// exactly the scalar sequence of operations.
using PopulationEvaluator = void (*)(const Genes* population, uint32_t count_population,
                                     const Vec3f* samples, uint32_t count_samples,
                                     float* fitness);

void evaluate_population_scalar(const Genes* population, uint32_t count_population,
                                const Vec3f* samples, uint32_t count_samples, float* fitness);

// Every sample of a dataset normalised, in the one way the GA computes it (for host paths that
// precompute them once instead of per generation). out must hold data.count entries.
void dataset_normalised(const Dataset& data, const Normalisation& norm, Vec3f* out);

// Fitness of one individual over the whole dataset.
struct FitnessSummary {
  float sse;       // Σ (1 - |X|)²
  float rms;       // sqrt(sse / n)
  float mean_abs;  // Σ |1 - |X|| / n
  uint32_t count;  // n
};

FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm);

}  // namespace ahrs::core
