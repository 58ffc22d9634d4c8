#include "ahrs/core/ga.hpp"

#include <math.h>

namespace ahrs::core {
namespace {

// The PRNG stream is fixed; the seed selects the starting state.
constexpr uint64_t kStream = 0x0a4b5c3d2e1f0987ULL;

float gene_bound(const GeneBounds& b, int gene) {
  switch (gene) {
    case kDx0:
    case kDx1:
    case kDx2: return b.bias;
    case kK00:
    case kK11:
    case kK22: return b.gain;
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

// The first i < Span with r < w[i], for non-decreasing w whose last entry exceeds r: a branch-free
// binary search with the span known at compile time, so the loop unrolls.
template <uint32_t Span>
uint32_t first_above(const float* w, float r) {
  uint32_t lo = 0;
#pragma GCC unroll 8
  for (uint32_t half = Span / 2; half > 0; half /= 2)
    lo += static_cast<uint32_t>(!(r < w[lo + half - 1])) * half;
  return lo;
}

void clamp(const GaState& st, Genes& g);
Accum fresh_accum(const GaState& st);
uint32_t select_parent(GaState& st, uint32_t r16);
uint32_t spin(const GaState& st, uint32_t r16, float total);
void mutate(GaState& st, Genes& g, float h);
void full_fitness(GaState& st, const Genes* pop, uint32_t count, float* fitness);

}  // namespace

GaSettings preset_paper() { return GaSettings{}; }

Status validate(const GaSettings& s) {
  const bool ok =
      s.population >= kMinPopulation && s.population <= kMaxPopulation &&
      s.elite + 2 <= s.population && s.subset >= kMinSubset && s.subset <= kMaxSubset &&
      s.generations >= 1 && s.generations <= kMaxGenerations &&
      // 0 turns mutation off; below 1e-3 the gap draw (ga_draw_gap) would loop for long.
      (s.mutation_probability == 0.0f ||
       (s.mutation_probability >= 1e-3f && s.mutation_probability <= 1.0f)) &&
      s.crossover_probability >= 0.0f && s.crossover_probability <= 1.0f && s.h0 > 0.0f &&
      s.h0 <= 1.0f && s.tolerance > 0.0f && s.tolerance < s.h0 &&
      (s.selection == Selection::roulette ||
       (s.selection == Selection::tournament && s.tournament_size >= 2 &&
        s.tournament_size <= s.population)) &&
      s.bounds.bias > 0.0f && s.bounds.bias <= 100.0f && s.bounds.gain > 0.0f &&
      s.bounds.gain < 1.0f && s.bounds.misalignment > 0.0f && s.bounds.misalignment <= 1.0f &&
      s.archive_interval <= s.generations && s.dip_weight >= 0.0f && s.dip_weight <= 1000.0f &&
      s.accel_tolerance > 0.0f && s.accel_tolerance <= 1.0f && s.gene_mask != 0 &&
      (s.gene_mask & ~kAllGenes) == 0 &&
      (s.final_scoring == FinalScoring::population || s.final_scoring == FinalScoring::elite);
  return ok ? Status::ok : Status::invalid_settings;
}

float decay_constant(const GaSettings& s) {
  return (s.tolerance * static_cast<float>(s.generations)) / (s.h0 - s.tolerance);
}

float mutation_step(float h0, float a, uint32_t generation) {
  const float i = static_cast<float>(generation);
  return h0 - (h0 * i) / (i + a);
}

DiagonalCheck check_diagonal(const Genes& g) {
  DiagonalCheck out;
  const int diag[3] = {kK00, kK11, kK22};
  for (int gene : diag)
    if (!(1.0f - g.s[gene] > 0.0f)) {
      out.mirror = gene;
      break;
    }
  // det(I - K) is the product of the diagonal for a triangular matrix; an element near zero
  // flattens the corrected field onto a plane.
  for (int gene : diag)
    if (1.0f - g.s[gene] < 0.05f) {
      out.degenerate = gene;
      break;
    }
  return out;
}

Status check_solution(const Genes& g, const Dataset& data, const Normalisation& n) {
  for (float v : g.s)
    if (!finite(v)) return Status::not_finite;
  const DiagonalCheck diag = check_diagonal(g);
  if (diag.mirror != kGeneCount) return Status::mirror_solution;
  if (diag.degenerate != kGeneCount) return Status::degenerate_solution;
  // A solution that maps every sample to (nearly) one point has a tiny fitness on any data:
  // compare the spread of corrected directions with that of the measured ones.
  SpreadAcc raw, corrected;
  const Coeffs c = coeffs_of(g);
  const float inv_scale = 1.0f / n.scale;
  for (uint32_t s = 0; s < data.count; ++s) {
    const Vec3f d = normalised(n, inv_scale, data.samples[s]);
    raw.add(d);
    corrected.add(ahrs::core::corrected(c, d));
  }
  if (corrected.spread() < 0.25f * raw.spread()) return Status::degenerate_solution;
  return Status::ok;
}

Status ga_start(GaState& st, const Dataset& data, const Normalisation& norm, const GaSettings& s) {
  st.running = false;
  if (validate(s) != Status::ok) return Status::invalid_settings;
  if (data.count > kDatasetCapacity) return Status::capacity_exceeded;
  if (data.count < static_cast<uint32_t>(kGeneCount) || data.count < s.subset)
    return Status::too_few_samples;
  if (!(norm.scale > 0.0f) || !finite(norm.scale)) return Status::degenerate_data;
  st.data = &data;
  st.norm = norm;
  st.inv_scale = 1.0f / norm.scale;
  st.settings = s;
  st.fitted_count = 0;
  for (int j = 0; j < kGeneCount; ++j) {
    const bool fitted = (s.gene_mask >> j) & 1u;
    st.bound[j] = fitted ? gene_bound(s.bounds, j) : 0.0f;
    if (fitted) st.fitted[st.fitted_count++] = static_cast<uint8_t>(j);
  }
  st.rng = Pcg32(s.seed, kStream);
  st.decay = decay_constant(s);
  st.generation = 0;
  st.current = 0;
  // Geometric distribution of the gap k (genes left unmutated before a mutated one):
  // P(gap <= k) = 1 - (1 - p)^(k+1), in double (exact IEEE on both targets), as 32-bit thresholds.
  {
    const double q = 1.0 - static_cast<double>(s.mutation_probability);
    double qk = q;
    for (uint32_t k = 0; k < kGapTable; ++k) {
      const double t = (1.0 - qk) * 4294967296.0;
      st.gap_cdf[k] = t >= 4294967295.0 ? 0xFFFFFFFFu : static_cast<uint32_t>(t);
      qk = qk * q;
    }
    // First guess for a draw whose top byte is b: every k with P(gap <= k) <= b·2^-8 is excluded.
    uint32_t k = 0;
    for (uint32_t b = 0; b < kGapGuess; ++b) {
      while (k < kGapTable - 1 && st.gap_cdf[k] <= (b << 24)) ++k;
      st.gap_guess[b] = static_cast<uint8_t>(k);
    }
  }
  // Strata of the subset draw: stratum k holds samples [st.stratum[k], st.stratum[k + 1]).
  for (uint32_t k = 0; k <= s.subset; ++k)
    st.stratum[k] = static_cast<uint16_t>((k * data.count) / s.subset);
  // Individual 0 is the identity correction: after normalisation it is already close. The others
  // are spread around it by the initial mutation step.
  Genes* const pop = ga_population(st);
  for (uint32_t i = 0; i < s.population; ++i) {
    for (int j = 0; j < kGeneCount; ++j) pop[i].s[j] = 0.0f;
    if (i == 0) continue;
    for (uint32_t f = 0; f < st.fitted_count; ++f)
      pop[i].s[st.fitted[f]] = s.h0 * st.rng.symmetric();
    clamp(st, pop[i]);
  }
  for (uint32_t i = 0; i < s.population; ++i) {
    st.fitness[i] = 0.0f;
    st.order[i] = static_cast<uint8_t>(i);
  }
  st.until_mutation = ga_draw_gap(st);
  st.has_archive = false;
  st.pending_count = 0;
  st.dip = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  st.data_gravity = 0;
  st.dip_ref = 0.0f;
  if (st.dip) {
    // The dip sums' reference (fitness.hpp, centred_dip): the mean dip cosine at the identity.
    st.dip_ref = dataset_fitness(Genes{}, data, norm, 0.0f, s.accel_tolerance).dip_mean;
    for (uint32_t k = 0; k < data.count; ++k) {
      const Vec3f g = gravity_direction(data, k, s.accel_tolerance);
      st.data_gravity += (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ? 1u : 0u;
    }
  }
  st.running = true;
  return Status::ok;
}

namespace {

void clamp(const GaState& st, Genes& g) {
  for (int j = 0; j < kGeneCount; ++j) {
    const float b = st.bound[j];
    if (g.s[j] > b) g.s[j] = b;
    if (g.s[j] < -b) g.s[j] = -b;
  }
}

}  // namespace

void ga_draw_subset(GaState& st) {
  const uint32_t n = st.settings.subset;
  st.subset_gravity = 0;
  if (n == st.data->count) {
    for (uint32_t k = 0; k < n; ++k) st.picked[k] = static_cast<uint16_t>(k);
  } else {
    // One sample per stratum, two strata per 32-bit draw.
    for (uint32_t k = 0; k < n; k += 2) {
      const uint32_t r = st.rng.next();
      st.picked[k] = static_cast<uint16_t>(
          st.stratum[k] + below16(st.rng, r & 0xFFFFu, st.stratum[k + 1] - st.stratum[k]));
      if (k + 1 < n)
        st.picked[k + 1] = static_cast<uint16_t>(
            st.stratum[k + 1] + below16(st.rng, r >> 16, st.stratum[k + 2] - st.stratum[k + 1]));
    }
  }
  if (st.field_table) {
    for (uint32_t k = 0; k < n; ++k) st.samples[k] = st.field_table[st.picked[k]];
  } else {
    for (uint32_t k = 0; k < n; ++k)
      st.samples[k] = normalised(st.norm, st.inv_scale, st.data->samples[st.picked[k]]);
  }
  if (!st.dip) return;
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t idx = st.picked[k];
    const Vec3f g = st.gravity_table
                        ? st.gravity_table[idx]
                        : gravity_direction(*st.data, idx, st.settings.accel_tolerance);
    st.gravity[k] = g;
    st.subset_gravity += (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ? 1u : 0u;
  }
}

namespace {

// An individual's sums before its first sample: centred on the run's dip reference, in the
// accelerometer term's noise-weighted form when the settings ask for it.
Accum fresh_accum(const GaState& st) {
  Accum a{0.0f, 0.0f, 0.0f, st.dip_ref};
  a.weighted = st.dip && st.settings.noise_weighted;
  return a;
}

}  // namespace

void ga_evaluate(GaState& st) {
  const uint32_t p = st.settings.population;
  for (uint32_t i = 0; i < p; ++i) st.acc[i] = fresh_accum(st);
  st.evaluator(ga_population(st), p, st.samples, st.dip ? st.gravity : nullptr, st.settings.subset,
               st.acc);
  for (uint32_t i = 0; i < p; ++i)
    st.fitness[i] = combined_fitness(st.acc[i], st.subset_gravity, st.settings.dip_weight);
  ga_rank(st);
}

// Finds the elite (best first), the best and the worst. Only that is needed, not a full sort.
// Ties go to the lower index, so every choice is fully determined.
void ga_rank(GaState& st) {
  const uint32_t p = st.settings.population;
  const uint32_t m = st.settings.elite > 0 ? st.settings.elite : 1;
  uint32_t worst = 0;
  uint32_t taken = 0;
  for (uint32_t i = 0; i < p; ++i) {
    const float f = st.fitness[i];
    if (f > st.fitness[worst]) worst = i;
    // Insertion into the sorted elite; strict comparisons keep the lower index ahead on ties.
    if (taken == m && !(f < st.fitness[st.order[m - 1]])) continue;
    uint32_t pos = taken < m ? taken++ : m - 1;
    while (pos > 0 && st.fitness[st.order[pos - 1]] > f) {
      st.order[pos] = st.order[pos - 1];
      --pos;
    }
    st.order[pos] = static_cast<uint8_t>(i);
  }
  st.worst = worst;
  st.best = st.order[0];
}

namespace {

// r16: 16 random bits for the roulette wheel (tournaments draw their own).
uint32_t select_parent(GaState& st, uint32_t r16) {
  const uint32_t p = st.settings.population;
  if (st.settings.selection == Selection::tournament) {
    uint32_t best = st.rng.below(p);
    for (uint32_t k = 1; k < st.settings.tournament_size; ++k) {
      const uint32_t c = st.rng.below(p);
      if (st.fitness[c] < st.fitness[best] || (st.fitness[c] == st.fitness[best] && c < best))
        best = c;
    }
    return best;
  }
  const float total = st.weight[p - 1];
  if (!(total > 0.0f)) return below16(st.rng, r16, p);  // all equal: every individual as likely
  return spin(st, r16, total);
}

// The roulette wheel: the first i with r < st.weight[i] (the cumulative weights never decrease;
// entries past the population hold the total). Branch-free binary search: the comparisons are
// unpredictable, and a mispredicted branch costs more than the whole search.
uint32_t spin(const GaState& st, uint32_t r16, float total) {
  const float r = (static_cast<float>(r16) * 0x1.0p-16f) * total;
  if (!(r < total)) return st.best;  // r rounded up to the total: take the best
  return first_above<kMaxPopulation>(st.weight, r);
}

}  // namespace

uint32_t ga_draw_gap(GaState& st) {
  if (!(st.settings.mutation_probability > 0.0f)) return 0x7FFFFFFFu;  // never (see mutate)
  uint32_t skipped = 0;
  for (;;) {
    const uint32_t r = st.rng.next();
    // Smallest k with r < P(gap <= k): from the first guess for r's top byte, a short scan (for
    // p = 1/9 most bytes hold no threshold, and the scan stops at once).
    if (r < st.gap_cdf[kGapTable - 1]) {
      uint32_t k = st.gap_guess[r >> 24];
      while (!(r < st.gap_cdf[k])) ++k;
      return skipped + k;
    }
    // The gap is at least kGapTable; the distribution is memoryless, so draw the rest afresh.
    skipped += kGapTable;
  }
}

namespace {

// Only mutated genes can leave their bounds (parents are inside them and crossover only swaps),
// so only they are clamped.
void mutate(GaState& st, Genes& g, float h) {
  if (!(st.settings.mutation_probability > 0.0f)) return;
  uint32_t j = st.until_mutation;  // position in the sequence of fitted genes
  while (j < st.fitted_count) {
    const uint32_t gene = st.fitted[j];
    const float b = st.bound[gene];
    float v = g.s[gene] + h * st.rng.symmetric();
    v = v > b ? b : v;
    v = v < -b ? -b : v;
    g.s[gene] = v;
    j = j + 1 + ga_draw_gap(st);
  }
  st.until_mutation = j - st.fitted_count;
}

}  // namespace

// Roulette weights F_worst - F_i, cumulative, in index order.
float ga_roulette_weights(GaState& st) {
  const uint32_t p = st.settings.population;
  const float worst = st.fitness[st.worst];
  float cum = 0.0f;
  for (uint32_t i = 0; i < p; ++i) {
    cum = cum + (worst - st.fitness[i]);
    st.weight[i] = cum;
  }
  for (uint32_t i = p; i < kMaxPopulation; ++i) st.weight[i] = cum;
  return cum;
}

void ga_breed(GaState& st) {
  const uint32_t p = st.settings.population;
  const float cum = ga_roulette_weights(st);
  const Genes* const pop = ga_population(st);
  Genes* const next = st.store[st.current ^ 1];
  const float h = mutation_step(st.settings.h0, st.decay, st.generation + 1);
  const bool roulette = st.settings.selection == Selection::roulette;
  const float spin_total = roulette ? cum : 0.0f;  // > 0: the common case, inlined below
  uint32_t n = 0;
  for (; n < st.settings.elite; ++n) next[n] = pop[st.order[n]];
  while (n < p) {
    const uint32_t pick = roulette ? st.rng.next() : 0u;
    // The children are bred in place; an odd last child's partner is bred and dropped.
    Genes& c1 = next[n];
    Genes& c2 = n + 1 < p ? next[n + 1] : st.spare;
    if (spin_total > 0.0f) {
      c1 = pop[spin(st, pick & 0xFFFFu, spin_total)];
      c2 = pop[spin(st, pick >> 16, spin_total)];
    } else {
      c1 = pop[select_parent(st, pick & 0xFFFFu)];
      c2 = pop[select_parent(st, pick >> 16)];
    }
    const uint32_t r = st.rng.next();
    if (static_cast<float>(r & 0xFFFFu) * 0x1.0p-16f < st.settings.crossover_probability) {
      const uint32_t cut = 1 + below16(st.rng, r >> 16, kGeneCount - 1);
      for (uint32_t j = cut; j < static_cast<uint32_t>(kGeneCount); ++j) {
        const float t = c1.s[j];
        c1.s[j] = c2.s[j];
        c2.s[j] = t;
      }
    }
    mutate(st, c1, h);
    mutate(st, c2, h);
    n += 2;
  }
  st.current ^= 1;
}

namespace {

// Each individual's fitness over the whole dataset through the evaluator, in chunks of the
// subset buffer; the evaluator continues each sum, so the result equals one sequential pass
// (dataset_fitness). Overwrites st.samples and st.gravity. count <= kMaxPopulation.
void full_fitness(GaState& st, const Genes* pop, uint32_t count, float* fitness) {
  for (uint32_t i = 0; i < count; ++i) st.acc[i] = fresh_accum(st);
  for (uint32_t first = 0; first < st.data->count; first += kMaxSubset) {
    uint32_t n = st.data->count - first;
    if (n > kMaxSubset) n = kMaxSubset;
    if (st.field_table && (!st.dip || st.gravity_table)) {
      st.evaluator(pop, count, st.field_table + first, st.dip ? st.gravity_table + first : nullptr,
                   n, st.acc);
      continue;
    }
    for (uint32_t k = 0; k < n; ++k) {
      st.samples[k] = normalised(st.norm, st.inv_scale, st.data->samples[first + k]);
      if (st.dip)
        st.gravity[k] = gravity_direction(*st.data, first + k, st.settings.accel_tolerance);
    }
    st.evaluator(pop, count, st.samples, st.dip ? st.gravity : nullptr, n, st.acc);
  }
  for (uint32_t i = 0; i < count; ++i)
    fitness[i] = combined_fitness(st.acc[i], st.data_gravity, st.settings.dip_weight);
}

}  // namespace

// The archive never feeds back into the population, so snapshots can wait and be scored in
// batches: each snapshot's sum is the same sequence whatever the batch (and a vector evaluator
// scores a batch in one pass), and taking them in order with a strict comparison keeps the
// earliest of equal scores, exactly as scoring them one at a time would.
bool ga_archive_due(const GaState& st) {
  const uint32_t iv = st.settings.archive_interval;
  return iv != 0 && st.generation * 2 >= st.settings.generations && st.generation % iv == 0;
}

void ga_archive(GaState& st, const Genes& best) {
  st.pending[st.pending_count++] = best;
  if (st.pending_count == kArchiveBatch) ga_score_pending(st);
}

void ga_score_pending(GaState& st) {
  if (st.pending_count == 0) return;
  float sse[kArchiveBatch];
  full_fitness(st, st.pending, st.pending_count, sse);
  for (uint32_t k = 0; k < st.pending_count; ++k) {
    if (!st.has_archive || sse[k] < st.archive_sse) {
      st.archive = st.pending[k];
      st.archive_sse = sse[k];
      st.has_archive = true;
    }
  }
  st.pending_count = 0;
}

bool ga_step(GaState& st, uint32_t max_generations) {
  if (!st.running) return false;
  for (uint32_t k = 0; k < max_generations && st.generation < st.settings.generations; ++k) {
    ga_draw_subset(st);
    ga_evaluate(st);
    if (ga_archive_due(st)) ga_archive(st, ga_population(st)[st.best]);
    ga_breed(st);
    ++st.generation;
  }
  return st.generation >= st.settings.generations;
}

GaProgress ga_progress(const GaState& st) {
  GaProgress p{};
  p.generation = st.generation;
  p.generations = st.settings.generations;
  p.best_fitness = st.generation == 0 ? 0.0f : st.fitness[st.best];
  p.step = mutation_step(st.settings.h0, st.decay, st.generation);
  return p;
}

Status ga_finish(GaState& st, GaResult& out) {
  if (!ga_done(st)) return Status::not_running;
  st.running = false;
  const uint32_t p = st.settings.population;
  ga_score_pending(st);
  // ga_breed put the elite first, best first: pop[0..elite) are the last generation's best.
  const Genes* const pop = ga_population(st);
  const uint32_t scored = st.settings.final_scoring == FinalScoring::elite && st.settings.elite > 0
                              ? st.settings.elite
                              : p;
  full_fitness(st, pop, scored, st.fitness);
  uint32_t best = 0;
  for (uint32_t i = 1; i < scored; ++i)
    if (st.fitness[i] < st.fitness[best]) best = i;
  out.genes = pop[best];
  if (st.has_archive && st.archive_sse < st.fitness[best]) out.genes = st.archive;
  out.norm = st.norm;
  // Dip statistics are reported whenever the data have an accelerometer (the quality gates use
  // them), whether or not the GA minimised them.
  out.fitness =
      st.dip ? dataset_fitness_centred(out.genes, *st.data, st.norm, st.settings.dip_weight,
                                       st.settings.accel_tolerance, st.dip_ref,
                                       st.settings.noise_weighted)
             : dataset_fitness(out.genes, *st.data, st.norm, 0.0f, st.settings.accel_tolerance);
  out.generations = st.generation;
  out.seed = st.settings.seed;
  out.dip_ref = st.dip_ref;
  return check_solution(out.genes, *st.data, st.norm);
}

}  // namespace ahrs::core
