// The fitness, defined once for the whole project:
//   F = Σ (1 - |D_i - K·D_i - ΔX|)²   in float32, over normalised samples
// (the paper prints signed deviations; squared ones are meant). During the search F is taken over
// the generation's random subset, for the final result over the whole dataset.
//
// How it is evaluated, on the board and on the host alike: with A = I - K,
//   |A·d - b|² = dᵀ(AᵀA)d - 2(Aᵀb)·d + bᵀb = Σ_j w_j·f_j + c
// where f = (dx², dy², dz², dx·dy, dx·dz, dy·dz, dx, dy, dz) depends only on the sample and
// (w, c) only on the individual. Features are computed once per generation for the subset and
// the nine weights once per individual, so one residual costs nine multiply-adds, a square root
// and three operations, instead of the direct form's matrix product. Every residual is computed
// in exactly this order of operations, which is what makes host fast paths bit-identical.
#pragma once
#include <math.h>

#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"

namespace ahrs::core {

inline constexpr int kFeatureCount = 9;
inline constexpr uint32_t kMaxPopulation = 64;

struct Features {
  float f[kFeatureCount];
};

inline Features features_of(Vec3f d) {
  return Features{{d.x * d.x, d.y * d.y, d.z * d.z, d.x * d.y, d.x * d.z, d.y * d.z, d.x, d.y,
                   d.z}};
}

// The individual's quadratic form: |A·d - b|² = Σ_j w[j]·f[j] + c.
struct QuadForm {
  float w[kFeatureCount];
  float c;
};

QuadForm quad_form(const Genes& g);

// The residual 1 - |A·d - b| in the one order of operations every path uses.
inline float residual(const QuadForm& q, const Features& f) {
  float s = q.w[0] * f.f[0];
  s = s + q.w[1] * f.f[1];
  s = s + q.w[2] * f.f[2];
  s = s + q.w[3] * f.f[3];
  s = s + q.w[4] * f.f[4];
  s = s + q.w[5] * f.f[5];
  s = s + q.w[6] * f.f[6];
  s = s + q.w[7] * f.f[7];
  s = s + q.w[8] * f.f[8];
  s = s + q.c;
  // Rounding can take a tiny |A·d - b|² below zero; the norm is then zero.
  s = s < 0.0f ? 0.0f : s;
  return 1.0f - sqrtf(s);
}

// The population's forms, one row per coefficient (w[0..8], then c), one column per individual,
// so that a vector lane on the host can serve one individual.
struct PopulationForms {
  float row[kFeatureCount + 1][kMaxPopulation];
};

void set_form(PopulationForms& p, uint32_t individual, const QuadForm& q);

// Adds Σ_s residual²(individual i, sample s), in sample order, to fitness[i] for i < population.
// Starting from the value passed in lets a long dataset be evaluated in chunks with the same
// result as in one pass. Every kernel must give bit-identical results to the scalar one.
using FitnessKernel = void (*)(const PopulationForms& forms, uint32_t population,
                               const Features* features, uint32_t count, float* fitness);

void fitness_kernel_scalar(const PopulationForms& forms, uint32_t population,
                           const Features* features, uint32_t count, float* fitness);

// Fitness of one individual over the whole dataset.
struct FitnessSummary {
  float sse;       // Σ (1 - |X|)²
  float rms;       // sqrt(sse / n)
  float mean_abs;  // Σ |1 - |X|| / n
  uint32_t count;  // n
};

FitnessSummary dataset_fitness(const Genes& g, const Dataset& data, const Normalisation& norm);

}  // namespace ahrs::core
