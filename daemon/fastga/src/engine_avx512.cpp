// Compiled with -mavx512f; called only after a runtime check (fastga.cpp). See engine.hpp.
//
// The engine runs a core::GaState (ga.hpp) through its own generation loop. Every statement that
// touches the PRNG mirrors one in core/src/ga.cpp, in the same order; every float operation on a
// gene or a fitness is the scalar one, lane by lane; the steps it takes as the core takes them
// (the start, the gap's long draws, the roulette weights, the archive, the finish) are the
// core's own ga_ functions. Where the engine would have to take a decision the core takes
// differently (a NaN fitness, a roulette whose total is not a positive finite number), it hands
// that generation to the core's ga_rank and ga_breed.
#include <immintrin.h>

#include <cstring>
#include <memory>

#include "avx512_ops.hpp"
#include "engine.hpp"
#include "lanes.hpp"

namespace ahrs::fastga::detail {
namespace {

constexpr uint32_t kLanes = 32;  // two registers of 16 floats
constexpr uint32_t kNoCut = core::kGeneCount;  // a crossover cut that swaps nothing

// Every loop over the two 16-lane halves carries `#pragma GCC unroll 2`: rolled, GCC keeps the
// per-half vectors (coefficients, sums, parent indices) in memory, and each sum of the sample
// loop then waits on a store (measured: the evaluation ran about 10% slower).

class Engine {
 public:
  Engine();
  [[nodiscard]] core::Status run(const core::Dataset& data, const core::Normalisation& norm,
                                 const core::GaSettings& s, const core::Vec3f* field,
                                 const core::Vec3f* gravity, core::GaResult& out);

 private:
  void load_rows();   // the state's population -> rows_
  void store_rows();  // rows_ -> the state's population
  void draw_picks();
  // The rows' correction per 16-lane half: A = I - K by its lower triangle, and -ΔX.
  struct Correction {
    V a00[2], a10[2], a11[2], a20[2], a21[2], a22[2], nb0[2], nb1[2], nb2[2];
  };
  // Inlined into the sample loops, which keep the coefficients in registers.
  [[gnu::always_inline]] static inline V corrected(const Correction& corr, int h, V dx, V dy,
                                                   V dz, V& cx, V& cy, V& cz);
  // Sample s of the subset (all: the subset is the dataset, in order) in every lane: its field,
  // its gravity direction and |g|², for the accelerometer term's loops.
  struct SampleLanes {
    V dx, dy, dz, gx, gy, gz, gg;
  };
  [[gnu::always_inline]] inline SampleLanes sample_lanes(uint32_t s, bool all) const;
  void evaluate_rows();
  void evaluate_rows_weighted(const Correction& corr);
  void rank_rows();
  // breed_rows' steps, inlined so that it compiles as the one function it was written as.
  [[gnu::always_inline]] inline uint32_t walk_draws(float h);
  [[gnu::always_inline]] inline void spread_draws(uint32_t mutations);
  [[gnu::always_inline]] inline void pick_parents(float total_weight, VI own[2]);
  [[gnu::always_inline]] inline void breed_children(const VI own[2]);
  void breed_rows();
  void archive_best();

  core::GaState ga_;
  // The population gene by gene: rows_[j][i] is gene j of individual i.
  alignas(64) float rows_[core::kGeneCount][kLanes];
  alignas(64) float bred_[core::kGeneCount][kLanes];
  alignas(64) float fit_[kLanes];
  // This generation's draws, per child lane: roulette numbers, crossover cut, mutations.
  alignas(64) uint32_t r16_[kLanes];
  alignas(64) uint32_t cut_[kLanes];
  alignas(64) int32_t partner_[kLanes];  // the lane bred with this one (itself for the elite)
  alignas(64) uint32_t elite_parent_[kLanes];
  // h·symmetric() where mutated; row kGeneCount is a scratch cell for the walk's selects.
  alignas(64) float delta_[core::kGeneCount + 1][kLanes];
  uint32_t mutated_[core::kGeneCount + 1];  // bit i: lane i's gene mutated
  // The walk's tables: mutation slot t (fitted gene t % F of bred child t / F) as gene and lane;
  // entry kScratchSlot, and pair kScratchPair, take the writes a token of the other kind makes.
  static constexpr uint32_t kScratchSlot = kLanes * core::kGeneCount;
  static constexpr uint32_t kScratchPair = kLanes / 2;
  uint8_t slot_gene_[kScratchSlot + 1];
  uint8_t slot_lane_[kScratchSlot + 1];
  uint32_t pick_[kScratchPair + 1];
  uint32_t pair_cut_[kScratchPair + 1];
  uint32_t pairs_ = 0;  // pairs bred per generation
  uint32_t cross_below_ = 0;  // x < this exactly when x·2^-16 < crossover_probability
  // The core's strata (GaState::stratum) as first sample and length, for vector loads.
  alignas(64) uint32_t stratum_first_[core::kMaxSubset];
  alignas(64) uint32_t stratum_len_[core::kMaxSubset];
  // The walk's mutations in stream order (at most one per slot, plus the token past the end).
  uint16_t mutation_slot_[kScratchSlot + 1];
  float mutation_delta_[kScratchSlot + 1];
  // Top bytes b whose range [b·2^24, (b+1)·2^24) holds two or more gap thresholds after
  // the core's first guess (GaState::gap_guess): only there does the gap scan need more than
  // one comparison.
  bool crowded_[core::kGapGuess];
  uint8_t has_gravity_[core::kDatasetCapacity];
  // This generation's fitness holds a NaN: the core's ga_rank and ga_breed decide.
  bool nan_ = false;
};

Engine::Engine() {
  // Lanes past the population are computed and never used; they start defined all the same.
  for (uint32_t i = 0; i < kLanes; ++i) {
    fit_[i] = 0.0f;
    r16_[i] = cut_[i] = elite_parent_[i] = 0;
    partner_[i] = static_cast<int32_t>(i);
    for (int j = 0; j < core::kGeneCount; ++j) rows_[j][i] = bred_[j][i] = 0.0f;
    for (int j = 0; j <= core::kGeneCount; ++j) delta_[j][i] = 0.0f;
  }
  for (uint32_t k = 0; k <= kScratchPair; ++k) pick_[k] = pair_cut_[k] = 0;
}

void Engine::load_rows() {
  for (uint32_t i = 0; i < kLanes; ++i)
    for (int j = 0; j < core::kGeneCount; ++j)
      rows_[j][i] = i < ga_.settings.population ? core::ga_population(ga_)[i].s[j] : 0.0f;
}

void Engine::store_rows() {
  for (uint32_t i = 0; i < ga_.settings.population; ++i)
    for (int j = 0; j < core::kGeneCount; ++j) core::ga_population(ga_)[i].s[j] = rows_[j][i];
}

// core::ga_draw_subset without the gather: the evaluator reads the table through ga_.picked.
void Engine::draw_picks() {
  const uint32_t n = ga_.settings.subset;
  if (n == ga_.data->count) {
    if (ga_.dip) ga_.subset_gravity = ga_.data_gravity;  // every sample, in order
    return;
  }
  // Sixteen strata per register: the 16-bit halves of eight numbers (drawn in pairs,
  // Pcg32::next_pair), low half first, are the picks' random bits in stratum order. That is
  // the core's stream as long as no below16 rejects. Where one might (its low half below the bound,
  // which for strata of 2^k samples never happens), and for subsets that are not a multiple of
  // 16, the core draws the subset itself (its gather into ga_.samples is then spare work).
  bool ours = n % 16 == 0;
  const core::Pcg32 saved = ga_.rng;
  if (ours) {
    alignas(64) uint32_t r[core::kMaxSubset / 2];
    for (uint32_t i = 0; i < n / 2; i += 2) ga_.rng.next_pair(r[i], r[i + 1]);
    __mmask16 low = 0;
    for (uint32_t k = 0; k < n; k += 16) {
      const VI r16 = _mm512_maskz_cvtepu16_epi32(
          kAll, _mm256_load_si256(reinterpret_cast<const __m256i*>(&r[k / 2])));
      const VI bound = _mm512_loadu_si512(&stratum_len_[k]);
      const VI m = _mm512_mullo_epi32(r16, bound);
      low |= _mm512_cmplt_epu32_mask(_mm512_and_si512(m, _mm512_set1_epi32(0xFFFF)), bound);
      const VI pick = _mm512_add_epi32(_mm512_loadu_si512(&stratum_first_[k]),
                                       _mm512_maskz_srli_epi32(kAll, m, 16));
      _mm512_mask_cvtepi32_storeu_epi16(&ga_.picked[k], kAll, pick);
    }
    ours = low == 0;
  }
  if (!ours) {
    ga_.rng = saved;
    core::ga_draw_subset(ga_);  // sets picked and subset_gravity
    return;
  }
  if (!ga_.dip) return;
  uint32_t count = 0;
  for (uint32_t k = 0; k < n; ++k) count += has_gravity_[ga_.picked[k]];
  ga_.subset_gravity = count;
}

// core::corrected and the length of the result (core::residual's square root), half h.
inline V Engine::corrected(const Correction& corr, int h, V dx, V dy, V dz, V& cx, V& cy, V& cz) {
  cx = _mm512_fmadd_ps(corr.a00[h], dx, corr.nb0[h]);
  cy = _mm512_fmadd_ps(corr.a11[h], dy, _mm512_fmadd_ps(corr.a10[h], dx, corr.nb1[h]));
  cz = _mm512_fmadd_ps(
      corr.a22[h], dz,
      _mm512_fmadd_ps(corr.a21[h], dy, _mm512_fmadd_ps(corr.a20[h], dx, corr.nb2[h])));
  return sqrt_v(_mm512_fmadd_ps(cz, cz, _mm512_fmadd_ps(cy, cy, _mm512_mul_ps(cx, cx))));
}

inline Engine::SampleLanes Engine::sample_lanes(uint32_t s, bool all) const {
  const uint32_t idx = all ? s : ga_.picked[s];
  const core::Vec3f& x = ga_.field_table[idx];
  const core::Vec3f& g = ga_.gravity_table[idx];
  SampleLanes l;
  l.dx = _mm512_set1_ps(x.x), l.dy = _mm512_set1_ps(x.y), l.dz = _mm512_set1_ps(x.z);
  l.gx = _mm512_set1_ps(g.x), l.gy = _mm512_set1_ps(g.y), l.gz = _mm512_set1_ps(g.z);
  l.gg = _mm512_fmadd_ps(l.gz, l.gz, _mm512_fmadd_ps(l.gy, l.gy, _mm512_mul_ps(l.gx, l.gx)));
  return l;
}

// core::evaluate_population_scalar and core::combined_fitness for all 32 lanes at once, the
// samples in subset order; each lane's sequence of operations is the scalar one (lanes.hpp).
void Engine::evaluate_rows() {
  using core::kDx0, core::kDx1, core::kDx2, core::kK00, core::kK10, core::kK11, core::kK20,
      core::kK21, core::kK22;
  const V one = _mm512_set1_ps(1.0f);
  Correction corr;
  V sse[2], s1[2], s2[2];
  #pragma GCC unroll 2
  for (int h = 0; h < 2; ++h) {
    auto gene = [&](int j) { return _mm512_load_ps(&rows_[j][16 * h]); };
    corr.a00[h] = _mm512_sub_ps(one, gene(kK00));
    corr.a10[h] = neg_v(gene(kK10));
    corr.a11[h] = _mm512_sub_ps(one, gene(kK11));
    corr.a20[h] = neg_v(gene(kK20));
    corr.a21[h] = neg_v(gene(kK21));
    corr.a22[h] = _mm512_sub_ps(one, gene(kK22));
    corr.nb0[h] = neg_v(gene(kDx0));
    corr.nb1[h] = neg_v(gene(kDx1));
    corr.nb2[h] = neg_v(gene(kDx2));
    sse[h] = s1[h] = s2[h] = _mm512_setzero_ps();
  }
  const uint32_t n = ga_.settings.subset;
  const bool all = n == ga_.data->count;  // then ga_.picked is not drawn: the subset is the dataset
  if (!ga_.dip) {
    for (uint32_t s = 0; s < n; ++s) {
      const core::Vec3f& x = ga_.field_table[all ? s : ga_.picked[s]];
      const V dx = _mm512_set1_ps(x.x), dy = _mm512_set1_ps(x.y), dz = _mm512_set1_ps(x.z);
      #pragma GCC unroll 2
      for (int h = 0; h < 2; ++h) {
        V cx, cy, cz;
        const V len = corrected(corr, h, dx, dy, dz, cx, cy, cz);
        const V r = _mm512_sub_ps(one, len);
        sse[h] = _mm512_fmadd_ps(r, r, sse[h]);
      }
    }
    #pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) _mm512_store_ps(&fit_[16 * h], sse[h]);
  } else if (ga_.settings.noise_weighted) {
    evaluate_rows_weighted(corr);
    return;
  } else {
    const V neg_ref = neg_v(_mm512_set1_ps(ga_.dip_ref));
    const V tiny = _mm512_set1_ps(1e-30f);
    for (uint32_t s = 0; s < n; ++s) {
      const SampleLanes l = sample_lanes(s, all);
      #pragma GCC unroll 2
      for (int h = 0; h < 2; ++h) {
        V cx, cy, cz;
        const V len = corrected(corr, h, l.dx, l.dy, l.dz, cx, cy, cz);
        const V r = _mm512_sub_ps(one, len);
        sse[h] = _mm512_fmadd_ps(r, r, sse[h]);
        const V dot =
            _mm512_fmadd_ps(l.gz, cz, _mm512_fmadd_ps(l.gy, cy, _mm512_mul_ps(l.gx, cx)));
        const V cos = _mm512_div_ps(dot, _mm512_add_ps(len, tiny));
        const V c = _mm512_fmadd_ps(neg_ref, l.gg, cos);
        s1[h] = _mm512_add_ps(s1[h], c);
        s2[h] = _mm512_fmadd_ps(c, c, s2[h]);
      }
    }
    // core::combined_fitness.
    const bool term = ga_.settings.dip_weight > 0.0f && ga_.subset_gravity > 0;
    const V ng = _mm512_set1_ps(static_cast<float>(ga_.subset_gravity));
    const V w = _mm512_set1_ps(ga_.settings.dip_weight);
    #pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) {
      const V spread = _mm512_sub_ps(s2[h], _mm512_div_ps(_mm512_mul_ps(s1[h], s1[h]), ng));
      _mm512_store_ps(&fit_[16 * h], term ? _mm512_fmadd_ps(w, spread, sse[h]) : sse[h]);
    }
  }
  for (uint32_t i = 0; i < ga_.settings.population; ++i) ga_.fitness[i] = fit_[i];
}

// evaluate_rows with the accelerometer term's noise-weighted form: core::add_weighted and
// core::combined_fitness lane by lane, as lanes.hpp.
void Engine::evaluate_rows_weighted(const Correction& corr) {
  const V one = _mm512_set1_ps(1.0f);
  const V tiny = _mm512_set1_ps(1e-30f);
  const V neg_ref = neg_v(_mm512_set1_ps(ga_.dip_ref));
  V sse[2], s1[2], s2[2], t0[2];
  for (int h = 0; h < 2; ++h) sse[h] = s1[h] = s2[h] = t0[h] = _mm512_setzero_ps();
  auto at_norm2 = [&](int h, V vx, V vy, V vz) {  // core::at_norm2
    const V p0 = _mm512_fmadd_ps(corr.a20[h], vz,
                                 _mm512_fmadd_ps(corr.a10[h], vy, _mm512_mul_ps(corr.a00[h], vx)));
    const V p1 = _mm512_fmadd_ps(corr.a21[h], vz, _mm512_mul_ps(corr.a11[h], vy));
    const V p2 = _mm512_mul_ps(corr.a22[h], vz);
    return _mm512_fmadd_ps(p2, p2, _mm512_fmadd_ps(p1, p1, _mm512_mul_ps(p0, p0)));
  };
  const uint32_t n = ga_.settings.subset;
  const bool all = n == ga_.data->count;
  for (uint32_t s = 0; s < n; ++s) {
    const SampleLanes l = sample_lanes(s, all);
    const V gx = l.gx, gy = l.gy, gz = l.gz, gg = l.gg;
    #pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) {
      V cx, cy, cz;
      const V len = corrected(corr, h, l.dx, l.dy, l.dz, cx, cy, cz);
      const V inv = _mm512_div_ps(one, _mm512_add_ps(len, tiny));
      const V ux = _mm512_mul_ps(cx, inv), uy = _mm512_mul_ps(cy, inv), uz = _mm512_mul_ps(cz, inv);
      const V r = _mm512_sub_ps(one, len);
      sse[h] = _mm512_fmadd_ps(r, _mm512_div_ps(r, at_norm2(h, ux, uy, uz)), sse[h]);
      const V dot = _mm512_fmadd_ps(gz, cz, _mm512_fmadd_ps(gy, cy, _mm512_mul_ps(gx, cx)));
      const V cos = _mm512_div_ps(dot, _mm512_add_ps(len, tiny));
      const V d = _mm512_fmadd_ps(neg_ref, gg, cos);
      const V nc = neg_v(cos);
      const V wx = _mm512_mul_ps(_mm512_fmadd_ps(nc, ux, gx), inv);
      const V wy = _mm512_mul_ps(_mm512_fmadd_ps(nc, uy, gy), inv);
      const V wz = _mm512_mul_ps(_mm512_fmadd_ps(nc, uz, gz), inv);
      const V iv = _mm512_div_ps(gg, _mm512_add_ps(at_norm2(h, wx, wy, wz), tiny));
      s1[h] = _mm512_fmadd_ps(d, iv, s1[h]);
      s2[h] = _mm512_fmadd_ps(d, _mm512_mul_ps(d, iv), s2[h]);
      t0[h] = _mm512_add_ps(t0[h], iv);
    }
  }
  // core::combined_fitness, weighted: sse where the term is off or a lane's t0 is not positive.
  const bool term = ga_.settings.dip_weight > 0.0f && ga_.subset_gravity > 0;
  const float ref = ga_.dip_ref;
  const V w = _mm512_set1_ps(ga_.settings.dip_weight * __builtin_fmaf(-ref, ref, 1.0f));
  #pragma GCC unroll 2
  for (int h = 0; h < 2; ++h) {
    const V spread = _mm512_sub_ps(s2[h], _mm512_div_ps(_mm512_mul_ps(s1[h], s1[h]), t0[h]));
    const __mmask16 on = _mm512_cmp_ps_mask(t0[h], _mm512_setzero_ps(), _CMP_GT_OQ);
    const V f = _mm512_mask_blend_ps(on, sse[h], _mm512_fmadd_ps(w, spread, sse[h]));
    _mm512_store_ps(&fit_[16 * h], term ? f : sse[h]);
  }
  for (uint32_t i = 0; i < ga_.settings.population; ++i) ga_.fitness[i] = fit_[i];
}

// core::ga_rank: the `elite` smallest by (fitness, index), best first, and the first of the
// largest. Without NaNs that is exactly what ga_rank's insertion finds; with one, ga_rank decides.
void Engine::rank_rows() {
  const uint32_t p = ga_.settings.population;
  const uint32_t live = p >= 32 ? 0xFFFFFFFFu : (1u << p) - 1u;
  const V lo = _mm512_load_ps(fit_), hi = _mm512_load_ps(fit_ + 16);
  auto both = [](__mmask16 a, __mmask16 b) { return uint32_t{a} | (uint32_t{b} << 16); };
  const uint32_t unordered =
      both(_mm512_cmp_ps_mask(lo, lo, _CMP_UNORD_Q), _mm512_cmp_ps_mask(hi, hi, _CMP_UNORD_Q));
  nan_ = (unordered & live) != 0;
  if (nan_) {
    core::ga_rank(ga_);
    return;
  }
  const V vtop = _mm512_set1_ps(reduce<true>(lo, hi, live));
  ga_.worst = static_cast<uint32_t>(__builtin_ctz(
      both(_mm512_cmp_ps_mask(lo, vtop, _CMP_EQ_OQ), _mm512_cmp_ps_mask(hi, vtop, _CMP_EQ_OQ)) &
      live));
  const uint32_t m = ga_.settings.elite > 0 ? ga_.settings.elite : 1;
  uint32_t left = live;
  for (uint32_t k = 0; k < m; ++k) {
    const V vmin = _mm512_set1_ps(reduce<false>(lo, hi, left));
    const uint32_t at = static_cast<uint32_t>(__builtin_ctz(
        both(_mm512_cmp_ps_mask(lo, vmin, _CMP_EQ_OQ), _mm512_cmp_ps_mask(hi, vmin, _CMP_EQ_OQ)) &
        left));
    ga_.order[k] = static_cast<uint8_t>(at);
    left &= ~(1u << at);
  }
  ga_.best = ga_.order[0];
}

// The archive's snapshot when one is due (core::ga_archive_due), the best individual read from
// the rows.
void Engine::archive_best() {
  if (!core::ga_archive_due(ga_)) return;
  core::Genes g;
  for (int j = 0; j < core::kGeneCount; ++j) g.s[j] = rows_[j][ga_.best];
  core::ga_archive(ga_, g);
}

// The draws. core::ga_breed takes, pair after pair, a roulette number and a crossover draw,
// then the two children's mutations, each a symmetric() and a gap draw: every one of those is
// two numbers, so the stream is a sequence of two-number tokens. Which kind a token is follows
// from the gap arithmetic alone: a mutation while the next mutated slot (fitted gene of a
// child, in breeding order) lies inside the pairs begun, else the next pair. Walked token by
// token with selects, the generation has one unpredictable branch (its end) instead of one
// per child. Only a gap of 64 or more draws further numbers (core::ga_draw_gap), rarely.
// Records the pairs' picks and cuts and the mutations (slot and delta, step h); returns how
// many mutations.
inline uint32_t Engine::walk_draws(float h) {
  static_assert(65536 % (core::kGeneCount - 1) == 0, "the cut's below16 never rejects");
  const bool mutation = ga_.settings.mutation_probability > 0.0f;
  const uint32_t span = 2 * ga_.fitted_count;  // mutation slots per pair
  const uint32_t cdf_last = ga_.gap_cdf[core::kGapTable - 1];
  core::Pcg32 rng = ga_.rng;
  uint32_t t = mutation ? ga_.until_mutation : 0xFFFFFFFFu;  // the next mutated slot
  uint32_t begun = 0, end = 0;  // pairs begun, and the slots they hold
  const uint32_t pairs = pairs_;
  uint32_t m = 0;  // mutations recorded
  // The kind of a token is a coin toss: it must never become a branch. The updates below are
  // written with all-ones/all-zeros masks because GCC turns the plain selects, and an ||, back
  // into branches; the loop's own test is the 64-bit borrows, so that it has a single branch.
  auto below = [](uint32_t x, uint32_t y) {  // 1 if x < y, by the borrow of x - y
    return static_cast<uint32_t>((uint64_t{x} - uint64_t{y}) >> 63);
  };
  while ((below(t, end) | below(begun, pairs)) != 0) {
    uint32_t a = 0, b = 0;
    rng.next_pair(a, b);
    const bool is_mutation = t < end;
    const uint32_t mut = 0u - below(t, end);  // all ones for a mutation
    uint32_t gap = 0;
    if (b < cdf_last) [[likely]] {
      // core::ga_draw_gap's scan, branch-free where the top byte's range holds at most one
      // threshold (all but the rare long gaps).
      gap = ga_.gap_guess[b >> 24];
      gap += b >= ga_.gap_cdf[gap] ? 1u : 0u;
      if (crowded_[b >> 24]) [[unlikely]]
        while (!(b < ga_.gap_cdf[gap])) ++gap;
    } else if (is_mutation) {
      // A gap of 64 or more, once in about 2000 mutations: the core's own draw, on its generator.
      ga_.rng = rng;
      gap = core::kGapTable + core::ga_draw_gap(ga_);
      rng = ga_.rng;
    }
    // (b & 0xFFFF)·2^-16 < p, in integers (cross_below_).
    const uint32_t cut =
        (b & 0xFFFFu) < cross_below_ ? 1 + (((b >> 16) * (core::kGeneCount - 1)) >> 16) : kNoCut;
    // Recorded in order and spread into the rows after the walk: a read-modify-write of the
    // masks here would chain the tokens through memory.
    mutation_slot_[m] = static_cast<uint16_t>(t);
    mutation_delta_[m] = h * core::Pcg32::symmetric_of(a);
    m += mut & 1u;
    const uint32_t pair = (kScratchPair & mut) | (begun & ~mut);
    pick_[pair] = a;
    pair_cut_[pair] = cut;
    t += (1 + gap) & mut;
    end += span & ~mut;
    begun += 1u & ~mut;
  }
  ga_.rng = rng;
  if (mutation) ga_.until_mutation = t - end;
  return m;
}

// The walk's records spread into the lanes: each mutation's delta and bit, each pair's two
// roulette numbers and its cut.
inline void Engine::spread_draws(uint32_t mutations) {
  for (uint32_t k = 0; k < mutations; ++k) {
    const uint32_t slot = mutation_slot_[k];
    delta_[slot_gene_[slot]][slot_lane_[slot]] = mutation_delta_[k];
    mutated_[slot_gene_[slot]] |= 1u << slot_lane_[slot];
  }
  for (uint32_t k = 0; k < pairs_; ++k) {
    const uint32_t n = ga_.settings.elite + 2 * k;
    r16_[n] = pick_[k] & 0xFFFFu;
    r16_[n + 1] = pick_[k] >> 16;
    cut_[n] = cut_[n + 1] = pair_cut_[k];
  }
}

// The parents: the core's roulette spin for every child lane (the first i with r < weight[i],
// counted), the elite's own parent elsewhere.
inline void Engine::pick_parents(float total_weight, VI own[2]) {
  const uint32_t first_child = ga_.settings.elite;
  const uint32_t lanes = first_child + 2 * pairs_;  // an odd population's dropped child included
  const V total = _mm512_set1_ps(total_weight);
  const V w_lo = _mm512_loadu_ps(ga_.weight), w_hi = _mm512_loadu_ps(ga_.weight + 16);
  #pragma GCC unroll 2
  for (int hf = 0; hf < 2; ++hf) {
    const V r = _mm512_mul_ps(
        _mm512_mul_ps(_mm512_mask_cvtepi32_ps(_mm512_setzero_ps(), kAll,
                                              _mm512_load_si512(&r16_[16 * hf])),
                      _mm512_set1_ps(0x1.0p-16f)),
        total);
    // The core's branch-free binary search (first_above), 16 lanes at a time: entries past the
    // population hold the total, and r < total, so 32 entries give the same answer as 64.
    VI count = _mm512_setzero_si512();
    for (int half = 16; half > 0; half /= 2) {
      const VI probe = _mm512_add_epi32(count, _mm512_set1_epi32(half - 1));
      const V w = _mm512_permutex2var_ps(w_lo, probe, w_hi);
      const __mmask16 above = _mm512_cmp_ps_mask(r, w, _CMP_LT_OQ);  // r < w[probe]
      count = _mm512_mask_add_epi32(count, static_cast<__mmask16>(~above), count,
                                    _mm512_set1_epi32(half));
    }
    const __mmask16 inside = _mm512_cmp_ps_mask(r, total, _CMP_LT_OQ);
    const VI best = _mm512_set1_epi32(static_cast<int>(ga_.best));
    VI parent = _mm512_mask_blend_epi32(inside, best, count);
    const uint32_t child_bits = ((lanes >= 32 ? 0xFFFFFFFFu : (1u << lanes) - 1u) &
                                 ~((1u << first_child) - 1u)) >> (16 * hf);
    parent = _mm512_mask_blend_epi32(static_cast<__mmask16>(child_bits),
                                     _mm512_load_si512(&elite_parent_[16 * hf]), parent);
    own[hf] = parent;
  }
}

// The children, gene by gene: before the cut from the lane's own parent, from the partner's
// after it; then the mutations, clamped as the core's mutate clamps.
inline void Engine::breed_children(const VI own[2]) {
  VI other[2], cut[2];
  #pragma GCC unroll 2
  for (int hf = 0; hf < 2; ++hf) {
    other[hf] = _mm512_permutex2var_epi32(own[0], _mm512_load_si512(&partner_[16 * hf]), own[1]);
    cut[hf] = _mm512_load_si512(&cut_[16 * hf]);
  }
  for (int j = 0; j < core::kGeneCount; ++j) {
    const V row_lo = _mm512_load_ps(rows_[j]), row_hi = _mm512_load_ps(rows_[j] + 16);
    const V b = _mm512_set1_ps(ga_.bound[j]);
    const V nb = neg_v(b);
    #pragma GCC unroll 2
    for (int hf = 0; hf < 2; ++hf) {
      const __mmask16 before = _mm512_cmpgt_epu32_mask(cut[hf], _mm512_set1_epi32(j));
      const VI src = _mm512_mask_blend_epi32(before, other[hf], own[hf]);
      V v = _mm512_permutex2var_ps(row_lo, src, row_hi);
      const __mmask16 mut = static_cast<__mmask16>(mutated_[j] >> (16 * hf));
      v = _mm512_mask_add_ps(v, mut, v, _mm512_load_ps(&delta_[j][16 * hf]));
      v = _mm512_mask_blend_ps(_mm512_mask_cmp_ps_mask(mut, v, b, _CMP_GT_OQ), v, b);
      v = _mm512_mask_blend_ps(_mm512_mask_cmp_ps_mask(mut, v, nb, _CMP_LT_OQ), v, nb);
      _mm512_store_ps(&bred_[j][16 * hf], v);
    }
  }
  std::memcpy(rows_, bred_, sizeof rows_);
}

// core::ga_breed in two passes: first every random draw in its order (pick, crossover draw,
// then the two children's mutations, pair after pair), none of which depends on the fitness;
// then the parents from the roulette and all children at once.
void Engine::breed_rows() {
  const float cum = core::ga_roulette_weights(ga_);
  if (nan_ || !(cum > 0.0f) || !(cum <= 3.4e38f)) {
    // ga_breed's other branches (equal fitness, NaN, overflow) consume the stream differently.
    store_rows();
    core::ga_breed(ga_);
    load_rows();
    return;
  }
  const float h = core::mutation_step(ga_.settings.h0, ga_.decay, ga_.generation + 1);
  for (uint32_t j = 0; j <= core::kGeneCount; ++j) mutated_[j] = 0;
  for (uint32_t n = 0; n < ga_.settings.elite; ++n) elite_parent_[n] = ga_.order[n];
  spread_draws(walk_draws(h));
  VI own[2];
  pick_parents(cum, own);
  breed_children(own);
}

core::Status Engine::run(const core::Dataset& data, const core::Normalisation& norm,
                         const core::GaSettings& s, const core::Vec3f* field,
                         const core::Vec3f* gravity, core::GaResult& out) {
  ga_.field_table = field;
  ga_.gravity_table = gravity;
  ga_.evaluator = eval_avx512;  // the archive's and ga_finish's whole-dataset scores
  const core::Status st = core::ga_start(ga_, data, norm, s);
  if (st != core::Status::ok) return st;
  if (ga_.dip && ga_.gravity_table == nullptr) return core::Status::invalid_settings;
  for (uint32_t k = 0; k < data.count; ++k) {
    const core::Vec3f& g = ga_.gravity_table ? ga_.gravity_table[k] : core::Vec3f{0, 0, 0};
    has_gravity_[k] = (g.x != 0.0f || g.y != 0.0f || g.z != 0.0f) ? 1 : 0;
  }
  if (s.subset == data.count) {
    for (uint32_t k = 0; k < s.subset; ++k) ga_.picked[k] = static_cast<uint16_t>(k);
  }
  // Fixed for the run: the lanes' partners, and which gene of which lane each slot is.
  pairs_ = (s.population - s.elite + 1) / 2;
  for (uint32_t n = 0; n < kLanes; ++n) {
    const bool child = n >= s.elite && n < s.elite + 2 * pairs_;
    partner_[n] = static_cast<int32_t>(child ? ((n - s.elite) % 2 == 0 ? n + 1 : n - 1) : n);
    if (!child) cut_[n] = kNoCut;
  }
  for (uint32_t t = 0; t < kScratchSlot; ++t) {
    const uint32_t f = ga_.fitted_count;
    slot_lane_[t] = static_cast<uint8_t>(s.elite + t / f < kLanes ? s.elite + t / f : 0);
    slot_gene_[t] = ga_.fitted[t % f];
  }
  {
    // The smallest x in [0, 65536] with !(x·2^-16 < p): the comparison only changes once.
    uint32_t lo = 0, hi = 65536;
    while (lo < hi) {
      const uint32_t mid = (lo + hi) / 2;
      if (static_cast<float>(mid) * 0x1.0p-16f < s.crossover_probability)
        lo = mid + 1;
      else
        hi = mid;
    }
    cross_below_ = lo;
  }
  for (uint32_t k = 0; k < s.subset; ++k) {
    stratum_first_[k] = ga_.stratum[k];
    stratum_len_[k] = ga_.stratum[k + 1] - ga_.stratum[k];
  }
  for (uint32_t b = 0; b < core::kGapGuess; ++b) {
    const uint32_t k = ga_.gap_guess[b];
    crowded_[b] = k + 1 < core::kGapTable && ga_.gap_cdf[k + 1] <= ((b << 24) | 0xFFFFFFu);
  }
  slot_lane_[kScratchSlot] = 0;
  slot_gene_[kScratchSlot] = core::kGeneCount;
  load_rows();
  // core::ga_step: subset, evaluation, archive, breeding.
  for (; ga_.generation < ga_.settings.generations; ++ga_.generation) {
    draw_picks();
    evaluate_rows();
    rank_rows();
    archive_best();
    breed_rows();
  }
  store_rows();
  return core::ga_finish(ga_, out);
}

}  // namespace

bool engine_supports(const core::GaSettings& s) {
  if (s.elite > s.population) return false;
  const uint32_t bred = s.elite + 2 * ((s.population - s.elite + 1) / 2);
  return s.selection == core::Selection::roulette && bred <= kLanes;
}

core::Status run_engine_avx512(const core::Dataset& data, const core::Normalisation& norm,
                               const core::GaSettings& settings, const core::Vec3f* field,
                               const core::Vec3f* gravity, core::GaResult& out) {
  auto engine = std::make_unique<Engine>();  // ~29 KB: not for the stack
  return engine->run(data, norm, settings, field, gravity, out);
}

}  // namespace ahrs::fastga::detail
