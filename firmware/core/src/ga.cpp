#include "ahrs/core/ga.hpp"

#include <math.h>

namespace ahrs::core {
namespace {

// The PRNG stream is fixed; the seed selects the starting state.
constexpr uint64_t kStream = 0x0a4b5c3d2e1f0987ULL;

constexpr float abs_f(float v) { return v < 0.0f ? -v : v; }

bool finite(float v) { return v == v && abs_f(v) <= 3.0e38f; }

float gene_bound(const GeneBounds& b, int gene) {
  switch (gene) {
    case kDx0: case kDx1: case kDx2: return b.bias;
    case kK00: case kK11: case kK22: return b.gain;
    default: return b.misalignment;
  }
}

// Circular spread of a set of directions: 1 - |mean of unit vectors|; 0 when all are parallel.
struct SpreadAcc {
  float x = 0, y = 0, z = 0;
  uint32_t n = 0;
  void add(Vec3f v) {
    const float len = sqrtf((v.x * v.x + v.y * v.y) + v.z * v.z);
    if (!(len > 1e-6f)) return;
    x = x + v.x / len;
    y = y + v.y / len;
    z = z + v.z / len;
    ++n;
  }
  float spread() const {
    if (n == 0) return 0.0f;
    const float m = sqrtf((x * x + y * y) + z * z) / static_cast<float>(n);
    return 1.0f - m;
  }
};

}  // namespace

GaSettings preset_paper() { return GaSettings{}; }

Status validate(const GaSettings& s) {
  const bool ok =
      s.population >= 4 && s.population <= kMaxPopulation && s.elite + 2 <= s.population &&
      s.subset >= static_cast<uint32_t>(kGeneCount) && s.subset <= kMaxSubset &&
      s.generations >= 1 && s.generations <= 10000000 &&
      s.mutation_probability >= 0.0f && s.mutation_probability <= 1.0f &&
      s.crossover_probability >= 0.0f && s.crossover_probability <= 1.0f &&
      s.h0 > 0.0f && s.h0 <= 1.0f && s.tolerance > 0.0f && s.tolerance < s.h0 &&
      (s.selection == Selection::roulette ||
       (s.selection == Selection::tournament && s.tournament_size >= 2 &&
        s.tournament_size <= s.population)) &&
      s.bounds.bias > 0.0f && s.bounds.bias <= 100.0f && s.bounds.gain > 0.0f &&
      s.bounds.gain < 1.0f && s.bounds.misalignment > 0.0f && s.bounds.misalignment <= 1.0f;
  return ok ? Status::ok : Status::invalid_settings;
}

float decay_constant(const GaSettings& s) {
  return (s.tolerance * static_cast<float>(s.generations)) / (s.h0 - s.tolerance);
}

float mutation_step(float h0, float a, uint32_t generation) {
  const float i = static_cast<float>(generation);
  return h0 - (h0 * i) / (i + a);
}

Status check_solution(const Genes& g, const Dataset& data, const Normalisation& n) {
  for (float v : g.s)
    if (!finite(v)) return Status::not_finite;
  const float diag[3] = {1.0f - g.s[kK00], 1.0f - g.s[kK11], 1.0f - g.s[kK22]};
  for (float d : diag)
    if (!(d > 0.0f)) return Status::mirror_solution;
  // det(I - K) is the product of the diagonal for a triangular matrix; an element near zero
  // flattens the corrected field onto a plane.
  for (float d : diag)
    if (d < 0.05f) return Status::degenerate_solution;
  // A solution that maps every sample to (nearly) one point has a tiny fitness on any data:
  // compare the spread of corrected directions with that of the measured ones.
  SpreadAcc raw, corrected;
  const float inv_scale = 1.0f / n.scale;
  for (uint32_t s = 0; s < data.count; ++s) {
    const Vec3f d = normalised(n, inv_scale, data.samples[s]);
    raw.add(d);
    corrected.add(correct(g, d));
  }
  if (corrected.spread() < 0.25f * raw.spread()) return Status::degenerate_solution;
  return Status::ok;
}

Status GaRun::start(const Dataset& data, const Normalisation& norm, const GaSettings& s) {
  running_ = false;
  if (validate(s) != Status::ok) return Status::invalid_settings;
  if (data.count > kDatasetCapacity) return Status::capacity_exceeded;
  if (data.count < static_cast<uint32_t>(kGeneCount) || data.count < s.subset)
    return Status::too_few_samples;
  if (!(norm.scale > 0.0f) || !finite(norm.scale)) return Status::degenerate_data;
  data_ = &data;
  norm_ = norm;
  inv_scale_ = 1.0f / norm.scale;
  settings_ = s;
  rng_ = Pcg32(s.seed, kStream);
  a_ = decay_constant(s);
  generation_ = 0;
  // Individual 0 is the identity correction: after normalisation it is already close. The others
  // are spread around it by the initial mutation step.
  for (uint32_t i = 0; i < s.population; ++i) {
    for (int j = 0; j < kGeneCount; ++j)
      pop_[i].s[j] = i == 0 ? 0.0f : s.h0 * rng_.symmetric();
    clamp(pop_[i]);
  }
  for (uint32_t i = 0; i < s.population; ++i) {
    fitness_[i] = 0.0f;
    order_[i] = static_cast<uint8_t>(i);
  }
  running_ = true;
  return Status::ok;
}

void GaRun::clamp(Genes& g) const {
  for (int j = 0; j < kGeneCount; ++j) {
    const float b = gene_bound(settings_.bounds, j);
    if (g.s[j] > b) g.s[j] = b;
    if (g.s[j] < -b) g.s[j] = -b;
  }
}

void GaRun::draw_subset() {
  const uint32_t n = settings_.subset;
  if (n == data_->count) {
    for (uint32_t k = 0; k < n; ++k)
      features_[k] = features_of(normalised(norm_, inv_scale_, data_->samples[k]));
    return;
  }
  for (uint32_t& w : picked_) w = 0;
  for (uint32_t k = 0; k < n; ++k) {
    uint32_t idx;
    do {
      idx = rng_.below(data_->count);
    } while (picked_[idx >> 5] & (1u << (idx & 31u)));
    picked_[idx >> 5] |= 1u << (idx & 31u);
    features_[k] = features_of(normalised(norm_, inv_scale_, data_->samples[idx]));
  }
}

void GaRun::evaluate(const Genes* pop) {
  const uint32_t p = settings_.population;
  for (uint32_t i = 0; i < p; ++i) {
    set_form(forms_, i, quad_form(pop[i]));
    fitness_[i] = 0.0f;
  }
  kernel_(forms_, p, features_, settings_.subset, fitness_);
  // Insertion sort, best first; ties keep the lower index, so the order is fully determined.
  for (uint32_t i = 0; i < p; ++i) order_[i] = static_cast<uint8_t>(i);
  for (uint32_t i = 1; i < p; ++i) {
    const uint8_t v = order_[i];
    uint32_t j = i;
    while (j > 0 && fitness_[v] < fitness_[order_[j - 1]]) {
      order_[j] = order_[j - 1];
      --j;
    }
    order_[j] = v;
  }
}

uint32_t GaRun::select_parent() {
  const uint32_t p = settings_.population;
  if (settings_.selection == Selection::tournament) {
    uint32_t best = rng_.below(p);
    for (uint32_t k = 1; k < settings_.tournament_size; ++k) {
      const uint32_t c = rng_.below(p);
      if (fitness_[c] < fitness_[best] || (fitness_[c] == fitness_[best] && c < best)) best = c;
    }
    return best;
  }
  const float total = weight_[p - 1];
  if (!(total > 0.0f)) return rng_.below(p);  // all equal: every individual as likely
  const float r = rng_.unit() * total;
  for (uint32_t i = 0; i < p; ++i)
    if (r < weight_[i]) return i;
  return order_[0];  // r rounded up to the total: take the best
}

void GaRun::mutate(Genes& g, float h) {
  for (int j = 0; j < kGeneCount; ++j)
    if (rng_.unit() < settings_.mutation_probability) g.s[j] = g.s[j] + h * rng_.symmetric();
  clamp(g);
}

void GaRun::breed() {
  const uint32_t p = settings_.population;
  // Roulette weights F_worst - F_i, cumulative, in index order.
  const float worst = fitness_[order_[p - 1]];
  float cum = 0.0f;
  for (uint32_t i = 0; i < p; ++i) {
    cum = cum + (worst - fitness_[i]);
    weight_[i] = cum;
  }
  const float h = mutation_step(settings_.h0, a_, generation_ + 1);
  uint32_t n = 0;
  for (; n < settings_.elite; ++n) next_[n] = pop_[order_[n]];
  while (n < p) {
    Genes c1 = pop_[select_parent()];
    Genes c2 = pop_[select_parent()];
    if (rng_.unit() < settings_.crossover_probability) {
      const uint32_t cut = 1 + rng_.below(kGeneCount - 1);
      for (uint32_t j = cut; j < static_cast<uint32_t>(kGeneCount); ++j) {
        const float t = c1.s[j];
        c1.s[j] = c2.s[j];
        c2.s[j] = t;
      }
    }
    mutate(c1, h);
    mutate(c2, h);
    next_[n++] = c1;
    if (n < p) next_[n++] = c2;
  }
  for (uint32_t i = 0; i < p; ++i) pop_[i] = next_[i];
}

bool GaRun::step(uint32_t max_generations) {
  if (!running_) return false;
  for (uint32_t k = 0; k < max_generations && generation_ < settings_.generations; ++k) {
    draw_subset();
    evaluate(pop_);
    breed();
    ++generation_;
  }
  return generation_ >= settings_.generations;
}

GaProgress GaRun::progress() const {
  GaProgress p{};
  p.generation = generation_;
  p.generations = settings_.generations;
  p.best_fitness = generation_ == 0 ? 0.0f : fitness_[order_[0]];
  p.step = mutation_step(settings_.h0, a_, generation_);
  return p;
}

Status GaRun::finish(GaResult& out) {
  if (!done()) return Status::not_running;
  running_ = false;
  const uint32_t p = settings_.population;
  for (uint32_t i = 0; i < p; ++i) {
    set_form(forms_, i, quad_form(pop_[i]));
    fitness_[i] = 0.0f;
  }
  // The whole dataset through the same kernel, in chunks of the subset buffer; the kernel
  // continues each sum, so the result equals one sequential pass (dataset_fitness).
  for (uint32_t first = 0; first < data_->count; first += kMaxSubset) {
    uint32_t n = data_->count - first;
    if (n > kMaxSubset) n = kMaxSubset;
    for (uint32_t k = 0; k < n; ++k)
      features_[k] = features_of(normalised(norm_, inv_scale_, data_->samples[first + k]));
    kernel_(forms_, p, features_, n, fitness_);
  }
  uint32_t best = 0;
  for (uint32_t i = 1; i < p; ++i)
    if (fitness_[i] < fitness_[best]) best = i;
  out.genes = pop_[best];
  out.norm = norm_;
  out.fitness = dataset_fitness(out.genes, *data_, norm_);
  out.generations = generation_;
  out.seed = settings_.seed;
  return check_solution(out.genes, *data_, norm_);
}

}  // namespace ahrs::core
