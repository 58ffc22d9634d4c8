#include "ahrs/core/ga.hpp"

#include <math.h>

namespace ahrs::core {
namespace {

// The PRNG stream is fixed; the seed selects the starting state.
constexpr uint64_t kStream = 0x0a4b5c3d2e1f0987ULL;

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

}  // namespace

GaSettings preset_paper() { return GaSettings{}; }

Status validate(const GaSettings& s) {
  const bool ok =
      s.population >= kMinPopulation && s.population <= kMaxPopulation &&
      s.elite + 2 <= s.population && s.subset >= kMinSubset && s.subset <= kMaxSubset &&
      s.generations >= 1 && s.generations <= 10000000 &&
      // 0 turns mutation off; below 1e-3 the gap draw (draw_gap) would loop for long.
      (s.mutation_probability == 0.0f ||
       (s.mutation_probability >= 1e-3f && s.mutation_probability <= 1.0f)) &&
      s.crossover_probability >= 0.0f && s.crossover_probability <= 1.0f &&
      s.h0 > 0.0f && s.h0 <= 1.0f && s.tolerance > 0.0f && s.tolerance < s.h0 &&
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
  fitted_count_ = 0;
  for (int j = 0; j < kGeneCount; ++j) {
    const bool fitted = (s.gene_mask >> j) & 1u;
    bound_[j] = fitted ? gene_bound(s.bounds, j) : 0.0f;
    if (fitted) fitted_[fitted_count_++] = static_cast<uint8_t>(j);
  }
  rng_ = Pcg32(s.seed, kStream);
  a_ = decay_constant(s);
  generation_ = 0;
  pop_ = generations_[0];
  next_ = generations_[1];
  // Geometric distribution of the gap k (genes left unmutated before a mutated one):
  // P(gap <= k) = 1 - (1 - p)^(k+1), in double (exact IEEE on both targets), as 32-bit thresholds.
  {
    const double q = 1.0 - static_cast<double>(s.mutation_probability);
    double qk = q;
    for (uint32_t k = 0; k < kGapTable; ++k) {
      const double t = (1.0 - qk) * 4294967296.0;
      gap_cdf_[k] = t >= 4294967295.0 ? 0xFFFFFFFFu : static_cast<uint32_t>(t);
      qk = qk * q;
    }
    // First guess for a draw whose top byte is b: every k with P(gap <= k) <= b·2^-8 is excluded.
    uint32_t k = 0;
    for (uint32_t b = 0; b < kGapGuess; ++b) {
      while (k < kGapTable - 1 && gap_cdf_[k] <= (b << 24)) ++k;
      gap_guess_[b] = static_cast<uint8_t>(k);
    }
  }
  // Strata of the subset draw: stratum k holds samples [stratum_[k], stratum_[k + 1]).
  for (uint32_t k = 0; k <= s.subset; ++k)
    stratum_[k] = static_cast<uint16_t>((k * data.count) / s.subset);
  // Individual 0 is the identity correction: after normalisation it is already close. The others
  // are spread around it by the initial mutation step.
  for (uint32_t i = 0; i < s.population; ++i) {
    for (int j = 0; j < kGeneCount; ++j) pop_[i].s[j] = 0.0f;
    if (i == 0) continue;
    for (uint32_t f = 0; f < fitted_count_; ++f) pop_[i].s[fitted_[f]] = s.h0 * rng_.symmetric();
    clamp(pop_[i]);
  }
  for (uint32_t i = 0; i < s.population; ++i) {
    fitness_[i] = 0.0f;
    order_[i] = static_cast<uint8_t>(i);
  }
  until_mutation_ = draw_gap();
  has_archive_ = false;
  pending_count_ = 0;
  dip_ = s.dip_weight > 0.0f && data.acc_scale > 0.0f;
  data_gravity_ = 0;
  dip_ref_ = 0.0f;
  if (dip_) {
    // The dip sums' reference (fitness.hpp, centred_dip): the mean dip cosine at the identity.
    dip_ref_ = dataset_fitness(Genes{}, data, norm, 0.0f, s.accel_tolerance).dip_mean;
    for (uint32_t k = 0; k < data.count; ++k) {
      const Vec3f g = gravity_direction(data, k, s.accel_tolerance);
      data_gravity_ += (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ? 1u : 0u;
    }
  }
  running_ = true;
  return Status::ok;
}

void GaRun::clamp(Genes& g) const {
  for (int j = 0; j < kGeneCount; ++j) {
    const float b = bound_[j];
    if (g.s[j] > b) g.s[j] = b;
    if (g.s[j] < -b) g.s[j] = -b;
  }
}

void GaRun::draw_subset() {
  const uint32_t n = settings_.subset;
  subset_gravity_ = 0;
  if (n == data_->count) {
    for (uint32_t k = 0; k < n; ++k) picked_[k] = static_cast<uint16_t>(k);
  } else {
    // One sample per stratum, two strata per 32-bit draw.
    for (uint32_t k = 0; k < n; k += 2) {
      const uint32_t r = rng_.next();
      picked_[k] = static_cast<uint16_t>(
          stratum_[k] + below16(rng_, r & 0xFFFFu, stratum_[k + 1] - stratum_[k]));
      if (k + 1 < n)
        picked_[k + 1] = static_cast<uint16_t>(
            stratum_[k + 1] + below16(rng_, r >> 16, stratum_[k + 2] - stratum_[k + 1]));
    }
  }
  if (table_) {
    for (uint32_t k = 0; k < n; ++k) samples_[k] = table_[picked_[k]];
  } else {
    for (uint32_t k = 0; k < n; ++k)
      samples_[k] = normalised(norm_, inv_scale_, data_->samples[picked_[k]]);
  }
  if (!dip_) return;
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t idx = picked_[k];
    const Vec3f g = gravity_table_ ? gravity_table_[idx]
                                   : gravity_direction(*data_, idx, settings_.accel_tolerance);
    gravity_[k] = g;
    subset_gravity_ += (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ? 1u : 0u;
  }
}


// An individual's sums before its first sample: centred on the run's dip reference, in the
// accelerometer term's noise-weighted form when the settings ask for it.
Accum GaRun::fresh_accum() const {
  Accum a{0.0f, 0.0f, 0.0f, dip_ref_};
  a.weighted = dip_ && settings_.noise_weighted;
  return a;
}

void GaRun::evaluate() {
  const uint32_t p = settings_.population;
  for (uint32_t i = 0; i < p; ++i) acc_[i] = fresh_accum();
  evaluator_(pop_, p, samples_, dip_ ? gravity_ : nullptr, settings_.subset, acc_);
  for (uint32_t i = 0; i < p; ++i)
    fitness_[i] = combined_fitness(acc_[i], subset_gravity_, settings_.dip_weight);
  rank();
}

// Finds the elite (best first), the best and the worst. Only that is needed, not a full sort.
// Ties go to the lower index, so every choice is fully determined.
void GaRun::rank() {
  const uint32_t p = settings_.population;
  const uint32_t m = settings_.elite > 0 ? settings_.elite : 1;
  uint32_t worst = 0;
  uint32_t taken = 0;
  for (uint32_t i = 0; i < p; ++i) {
    const float f = fitness_[i];
    if (f > fitness_[worst]) worst = i;
    // Insertion into the sorted elite; strict comparisons keep the lower index ahead on ties.
    if (taken == m && !(f < fitness_[order_[m - 1]])) continue;
    uint32_t pos = taken < m ? taken++ : m - 1;
    while (pos > 0 && fitness_[order_[pos - 1]] > f) {
      order_[pos] = order_[pos - 1];
      --pos;
    }
    order_[pos] = static_cast<uint8_t>(i);
  }
  worst_ = worst;
  best_ = order_[0];
}

// r16: 16 random bits for the roulette wheel (tournaments draw their own).
uint32_t GaRun::select_parent(uint32_t r16) {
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
  if (!(total > 0.0f)) return below16(rng_, r16, p);  // all equal: every individual as likely
  return spin(r16, total);
}

// The roulette wheel: the first i with r < weight_[i] (the cumulative weights never decrease;
// entries past the population hold the total). Branch-free binary search: the comparisons are
// unpredictable, and a mispredicted branch costs more than the whole search.
inline uint32_t GaRun::spin(uint32_t r16, float total) const {
  const float r = (static_cast<float>(r16) * 0x1.0p-16f) * total;
  if (!(r < total)) return best_;  // r rounded up to the total: take the best
  return first_above<kMaxPopulation>(weight_, r);
}

uint32_t GaRun::draw_gap() {
  if (!(settings_.mutation_probability > 0.0f)) return 0x7FFFFFFFu;  // never (see mutate)
  uint32_t skipped = 0;
  for (;;) {
    const uint32_t r = rng_.next();
    // Smallest k with r < P(gap <= k): from the first guess for r's top byte, a short scan (for
    // p = 1/9 most bytes hold no threshold, and the scan stops at once).
    if (r < gap_cdf_[kGapTable - 1]) {
      uint32_t k = gap_guess_[r >> 24];
      while (!(r < gap_cdf_[k])) ++k;
      return skipped + k;
    }
    // The gap is at least kGapTable; the distribution is memoryless, so draw the rest afresh.
    skipped += kGapTable;
  }
}

// Only mutated genes can leave their bounds (parents are inside them and crossover only swaps),
// so only they are clamped.
void GaRun::mutate(Genes& g, float h) {
  if (!(settings_.mutation_probability > 0.0f)) return;
  uint32_t j = until_mutation_;  // position in the sequence of fitted genes
  while (j < fitted_count_) {
    const uint32_t gene = fitted_[j];
    const float b = bound_[gene];
    float v = g.s[gene] + h * rng_.symmetric();
    v = v > b ? b : v;
    v = v < -b ? -b : v;
    g.s[gene] = v;
    j = j + 1 + draw_gap();
  }
  until_mutation_ = j - fitted_count_;
}

void GaRun::breed() {
  const uint32_t p = settings_.population;
  // Roulette weights F_worst - F_i, cumulative, in index order.
  const float worst = fitness_[worst_];
  float cum = 0.0f;
  for (uint32_t i = 0; i < p; ++i) {
    cum = cum + (worst - fitness_[i]);
    weight_[i] = cum;
  }
  for (uint32_t i = p; i < kMaxPopulation; ++i) weight_[i] = cum;
  const float h = mutation_step(settings_.h0, a_, generation_ + 1);
  const bool roulette = settings_.selection == Selection::roulette;
  const float spin_total = roulette ? cum : 0.0f;  // > 0: the common case, inlined below
  uint32_t n = 0;
  for (; n < settings_.elite; ++n) next_[n] = pop_[order_[n]];
  while (n < p) {
    const uint32_t pick = roulette ? rng_.next() : 0u;
    // The children are bred in place; an odd last child's partner is bred and dropped.
    Genes& c1 = next_[n];
    Genes& c2 = n + 1 < p ? next_[n + 1] : spare_;
    if (spin_total > 0.0f) {
      c1 = pop_[spin(pick & 0xFFFFu, spin_total)];
      c2 = pop_[spin(pick >> 16, spin_total)];
    } else {
      c1 = pop_[select_parent(pick & 0xFFFFu)];
      c2 = pop_[select_parent(pick >> 16)];
    }
    const uint32_t r = rng_.next();
    if (static_cast<float>(r & 0xFFFFu) * 0x1.0p-16f < settings_.crossover_probability) {
      const uint32_t cut = 1 + below16(rng_, r >> 16, kGeneCount - 1);
      for (uint32_t j = cut; j < static_cast<uint32_t>(kGeneCount); ++j) {
        const float t = c1.s[j];
        c1.s[j] = c2.s[j];
        c2.s[j] = t;
      }
    }
    mutate(c1, h);
    mutate(c2, h);
    n += 2;
  }
  Genes* const bred = next_;
  next_ = pop_;
  pop_ = bred;
}

// Each individual's fitness over the whole dataset through the evaluator, in chunks of the
// subset buffer; the evaluator continues each sum, so the result equals one sequential pass
// (dataset_fitness). Overwrites samples_ and gravity_. count <= kMaxPopulation.
void GaRun::full_fitness(const Genes* pop, uint32_t count, float* fitness) {
  for (uint32_t i = 0; i < count; ++i) acc_[i] = fresh_accum();
  for (uint32_t first = 0; first < data_->count; first += kMaxSubset) {
    uint32_t n = data_->count - first;
    if (n > kMaxSubset) n = kMaxSubset;
    if (table_ && (!dip_ || gravity_table_)) {
      evaluator_(pop, count, table_ + first, dip_ ? gravity_table_ + first : nullptr, n, acc_);
      continue;
    }
    for (uint32_t k = 0; k < n; ++k) {
      samples_[k] = normalised(norm_, inv_scale_, data_->samples[first + k]);
      if (dip_) gravity_[k] = gravity_direction(*data_, first + k, settings_.accel_tolerance);
    }
    evaluator_(pop, count, samples_, dip_ ? gravity_ : nullptr, n, acc_);
  }
  for (uint32_t i = 0; i < count; ++i)
    fitness[i] = combined_fitness(acc_[i], data_gravity_, settings_.dip_weight);
}

// The archive never feeds back into the population, so snapshots can wait and be scored in
// batches: each snapshot's sum is the same sequence whatever the batch (and a vector evaluator
// scores a batch in one pass), and taking them in order with a strict comparison keeps the
// earliest of equal scores, exactly as scoring them one at a time would.
void GaRun::archive_elite() {
  const uint32_t iv = settings_.archive_interval;
  if (iv == 0 || generation_ * 2 < settings_.generations || generation_ % iv != 0) return;
  pending_[pending_count_++] = pop_[best_];
  if (pending_count_ == kArchiveBatch) score_pending();
}

void GaRun::score_pending() {
  if (pending_count_ == 0) return;
  float sse[kArchiveBatch];
  full_fitness(pending_, pending_count_, sse);
  for (uint32_t k = 0; k < pending_count_; ++k) {
    if (!has_archive_ || sse[k] < archive_sse_) {
      archive_ = pending_[k];
      archive_sse_ = sse[k];
      has_archive_ = true;
    }
  }
  pending_count_ = 0;
}

bool GaRun::step(uint32_t max_generations) {
  if (!running_) return false;
  for (uint32_t k = 0; k < max_generations && generation_ < settings_.generations; ++k) {
    draw_subset();
    evaluate();
    archive_elite();
    breed();
    ++generation_;
  }
  return generation_ >= settings_.generations;
}

GaProgress GaRun::progress() const {
  GaProgress p{};
  p.generation = generation_;
  p.generations = settings_.generations;
  p.best_fitness = generation_ == 0 ? 0.0f : fitness_[best_];
  p.step = mutation_step(settings_.h0, a_, generation_);
  return p;
}

Status GaRun::finish(GaResult& out) {
  if (!done()) return Status::not_running;
  running_ = false;
  const uint32_t p = settings_.population;
  score_pending();
  // breed() put the elite first, best first: pop_[0..elite) are the last generation's best.
  const uint32_t scored =
      settings_.final_scoring == FinalScoring::elite && settings_.elite > 0 ? settings_.elite : p;
  full_fitness(pop_, scored, fitness_);
  uint32_t best = 0;
  for (uint32_t i = 1; i < scored; ++i)
    if (fitness_[i] < fitness_[best]) best = i;
  out.genes = pop_[best];
  if (has_archive_ && archive_sse_ < fitness_[best]) out.genes = archive_;
  out.norm = norm_;
  // Dip statistics are reported whenever the data have an accelerometer (the quality gates use
  // them), whether or not the GA minimised them.
  out.fitness = dip_ ? dataset_fitness_centred(out.genes, *data_, norm_, settings_.dip_weight,
                                               settings_.accel_tolerance, dip_ref_,
                                               settings_.noise_weighted)
                     : dataset_fitness(out.genes, *data_, norm_, 0.0f, settings_.accel_tolerance);
  out.generations = generation_;
  out.seed = settings_.seed;
  out.dip_ref = dip_ref_;
  return check_solution(out.genes, *data_, norm_);
}

}  // namespace ahrs::core
