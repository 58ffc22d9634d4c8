// The genetic algorithm of the paper (section 4, Table 1), runnable in slices so the board keeps
// answering its host while it calibrates.
//
// Scheme (the paper names elitism and cites Obitko's tutorial, whose basic GA is used here):
//  - population of `population` individuals, each nine genes (see model.hpp), in normalised units;
//  - each generation draws `subset` distinct samples at random, shared by all individuals, and
//    evaluates every individual's fitness F on them (fitness.hpp). The draw is stratified: the
//    dataset (in collection order, so in manoeuvre order) is cut into `subset` equal runs and one
//    sample is drawn from each. Every sample is still as likely as any other, the subset needs no
//    check for repeats, and it spreads over the whole manoeuvre (stratified sampling with
//    proportional allocation: its subset fitness varies no more than a simple random draw's);
//  - the `elite` best pass unchanged; the rest are children of parents chosen by roulette wheel
//    (probability proportional to F_worst - F_i, "fitness windowing", since F is minimised and
//    roulette needs weights that grow with quality) or, optionally, by tournament;
//  - one-point crossover with probability `crossover_probability` (cut after gene 1..8);
//    selection and crossover take 16 bits of a 32-bit draw each (roulette on a 2^-16 grid, the
//    crossover decision on a 2^-16 grid and its cut from the other half of the same draw):
//    random numbers are the largest cost of a generation on the board after the residuals;
//  - each gene of a child mutates with probability `mutation_probability` by h_i·u, u uniform in
//    [-1, 1), and is clamped to its bounds. The genes of a generation's children are taken as one
//    sequence and the gap to the next mutated gene is drawn from its geometric distribution (one
//    random number per mutation instead of one per gene: the same Bernoulli(p) per gene, with
//    p resolved to 2^-32); h_i = h0 - h0·i/(i + a) (hyperbolic decay), where
//    a = t·i_max/(h0 - t) so the step ends at the target tolerance t (t = 0.018: a = 1646);
//  - `gene_mask` selects the genes fitted (a reduced model for poor coverage); the others stay
//    0 in every individual and mutation runs over the fitted genes only;
//  - after the last generation every individual is evaluated on the whole dataset and the best
//    is the result, checked against mirror and degenerate solutions. When a refinement follows
//    (refine.hpp), only the elite is (FinalScoring::elite): the refinement goes to the optimum
//    from any good start, and scoring the other 30 of 32 individuals on 4096 samples would cost
//    the board 30 × 4096 residuals for nothing.
// One addition to the paper's scheme, because a 64-sample subset makes the elite's fitness noisy
// and so the elite wanders around the optimum: in the second half of the run, every
// `archive_interval` generations the generation's best is also scored on the whole dataset, and
// the best so scored competes with the final population (bench/README.md: it halves the mean
// parameter error and the seed-to-seed spread, at ~10% more work). archive_interval = 0 gives
// the paper's scheme alone.
// Everything is float32 with a fixed order of operations and the own PRNG (pcg32.hpp): the same
// seed, settings and data give bit-identical results on the host and on the board.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/fitness.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/status.hpp"

namespace ahrs::core {

// The limits of GaSettings (validate() checks them; the board's cal_start, the daemon's and
// ahrsctl's options take theirs from here): population, subset (at least the nine genes),
// generations, and the elite, which leaves at least two individuals to breed.
inline constexpr uint32_t kMinPopulation = 4;
inline constexpr uint32_t kMaxPopulation = 64;
inline constexpr uint32_t kMinSubset = kGeneCount;
inline constexpr uint32_t kMaxSubset = 256;
inline constexpr uint32_t kMaxGenerations = 10000000;
inline constexpr uint32_t kMaxElite = kMaxPopulation - 2;
// Mutation gaps are drawn from a table of this many entries (see ga_draw_gap).
inline constexpr uint32_t kGapTable = 64;
// Archive snapshots are scored on the whole dataset in batches of this many (see ga_archive).
inline constexpr uint32_t kArchiveBatch = 16;
// Mutation gaps: the table of kGapTable thresholds is searched from a first guess looked up by the
// top 8 bits of the draw (see ga_draw_gap).
inline constexpr uint32_t kGapGuess = 256;

enum class Selection : uint8_t { roulette = 0, tournament = 1 };

// Which individuals of the last generation finish() scores on the whole dataset: all of them (the
// paper's scheme), or only the elite carried over from the last evaluated generation (the best on
// its subset first; the whole population when there is no elite). The archive competes in both.
enum class FinalScoring : uint8_t { population = 0, elite = 1 };

// Symmetric bounds |gene| <= bound, in normalised units. With |k_ii| <= gain < 1 every diagonal
// element of I - K stays positive, which excludes the mirror solution by construction.
// gain 0.9: real sensors need room after the sphere-fit normalisation (the QMC5883L recording in
// shared/data needs k11 = -0.63).
struct GeneBounds {
  float bias = 1.0f;
  float gain = 0.9f;
  float misalignment = 0.5f;
};

struct GaSettings {
  uint32_t population = 32;
  uint32_t subset = 64;
  uint32_t generations = 7500;
  uint32_t elite = 2;
  float mutation_probability = 1.0f / 9.0f;
  float crossover_probability = 0.8f;
  float h0 = 0.1f;           // initial mutation step
  float tolerance = 0.018f;  // t: the step reached at the last generation
  Selection selection = Selection::roulette;
  uint32_t tournament_size = 2;
  GeneBounds bounds{};
  uint32_t archive_interval = 10;  // 0: off
  // The accelerometer term (fitness.hpp): its weight λ (0: off, the paper's fitness) and how far
  // from 1 g the accelerometer's magnitude may be for a sample to count as still.
  float dip_weight = 0.0f;
  float accel_tolerance = 0.1f;
  // With the accelerometer term: its noise-weighted form (fitness.hpp), the refinement's
  // objective, so that the refinement starts from the GA's answer to its own question.
  bool noise_weighted = false;
  // Bit i set: gene i (model.hpp order) is fitted; the others stay 0. Not 0.
  uint16_t gene_mask = kAllGenes;
  uint64_t seed = 1;
  FinalScoring final_scoring = FinalScoring::population;
};

// Table 1 of the paper.
GaSettings preset_paper();

// Checks every field against its range; invalid_settings when one is outside.
[[nodiscard]] Status validate(const GaSettings& s);

// a = t·i_max/(h0 - t), and h_i = h0 - h0·i/(i + a).
float decay_constant(const GaSettings& s);
float mutation_step(float h0, float a, uint32_t generation);

struct GaProgress {
  uint32_t generation;   // generations completed
  uint32_t generations;  // of this many
  float best_fitness;    // best F on the last generation's subset
  float step;            // current mutation step h_i
};

struct GaResult {
  Genes genes;
  Normalisation norm;
  FitnessSummary fitness;  // over the whole dataset
  uint32_t generations;
  uint64_t seed;
  float dip_ref = 0.0f;  // GaRun::dip_ref() of the run (0 without the accelerometer term)
};

// Checks a solution (normalised units) against the mirror and degenerate guards on its dataset:
// mirror_solution when a diagonal element of I - K is not positive, degenerate_solution when
// I - K is (nearly) singular or the corrected samples collapse towards one direction.
[[nodiscard]] Status check_solution(const Genes& g, const Dataset& data, const Normalisation& n);

// check_solution's diagonal checks, which need no dataset, with the gene each one found: the
// first k_ii whose 1 - k_ii is not positive (mirror) and the first whose 1 - k_ii is below 0.05
// (degenerate: det(I - K), the product of the diagonal, near 0); kGeneCount where none. The
// gates (quality.hpp) report that gene, so they take it from here instead of repeating the test.
struct DiagonalCheck {
  int mirror = kGeneCount;
  int degenerate = kGeneCount;
};
[[nodiscard]] DiagonalCheck check_diagonal(const Genes& g);

// The state of one run, as a plain struct, and the steps of a generation as free functions on it
// (ga_ below). GaRun is how the board and most of the host run it. The host's fast engine
// (daemon/fastga, engine.hpp) runs the same struct through a vectorised generation loop of its
// own and calls these steps wherever it takes the same decision, so the fields are its contract
// with this file: what each holds, and when, is documented here, and a change to one is a change
// to both. It is a struct of arrays with no pointer into itself, so it may be copied (about
// 15 KB: not for the board's stack).
struct GaState {
  // Fixed by ga_start.
  const Dataset* data = nullptr;  // alive and unchanged until ga_finish
  Normalisation norm{};
  float inv_scale = 1.0f;  // 1 / norm.scale
  GaSettings settings{};
  float decay = 0.0f;          // a of mutation_step
  bool dip = false;            // accelerometer term on (weight > 0 and the data have one)
  uint32_t data_gravity = 0;   // samples of the whole dataset with a gravity direction
  float dip_ref = 0.0f;        // reference of the centred dip sums (fitness.hpp)
  float bound[kGeneCount];     // |gene| bound per gene; 0 for a gene not fitted
  uint8_t fitted[kGeneCount];  // the genes fitted (gene_mask), in order
  uint32_t fitted_count = kGeneCount;
  uint32_t gap_cdf[kGapTable];       // P(gap <= k) in units of 2^-32
  uint8_t gap_guess[kGapGuess];      // smallest k with gap_cdf[k] > b·2^24, for top byte b
  uint16_t stratum[kMaxSubset + 1];  // first sample of each stratum of the subset draw

  // Set before ga_start and kept by it.
  PopulationEvaluator evaluator = evaluate_population_scalar;
  // Host only: every sample normalised, and its gravity direction (GaRun::set_sample_table).
  const Vec3f* field_table = nullptr;
  const Vec3f* gravity_table = nullptr;

  // The run so far.
  bool running = false;
  uint32_t generation = 0;  // generations completed
  Pcg32 rng{0, 0};
  uint32_t until_mutation = 0;     // fitted genes left before the next mutated one
  Genes store[2][kMaxPopulation];  // this generation's population and the next, by `current`
  uint32_t current = 0;            // store[current] is the population (ga_population)
  Genes spare{};                   // an odd population's last child, bred and dropped

  // The last generation: its subset, evaluation and ranking.
  uint16_t picked[kMaxSubset];  // the subset: sample indices
  Vec3f samples[kMaxSubset];    // the subset, normalised
  Vec3f gravity[kMaxSubset];    // and its gravity directions (accelerometer term only)
  uint32_t subset_gravity = 0;  // samples of the subset with a gravity direction
  Accum acc[kMaxPopulation];
  float fitness[kMaxPopulation];
  uint8_t order[kMaxPopulation];  // the elite, best first (only `elite` entries are kept)
  uint32_t best = 0;              // best and worst individual of the last ranking
  uint32_t worst = 0;
  float weight[kMaxPopulation];  // roulette weights, cumulative; the total past the population

  // The archive: the best of the elite snapshots scored on the whole dataset, and the snapshots
  // waiting to be scored.
  Genes archive{};
  float archive_sse = 0.0f;
  bool has_archive = false;
  Genes pending[kArchiveBatch];
  uint32_t pending_count = 0;
};

inline Genes* ga_population(GaState& st) { return st.store[st.current]; }
inline const Genes* ga_population(const GaState& st) { return st.store[st.current]; }

// Checks the settings and the data, fixes the run's tables and draws the first population.
// Keeps evaluator, field_table and gravity_table.
[[nodiscard]] Status ga_start(GaState& st, const Dataset& data, const Normalisation& norm,
                              const GaSettings& s);
// One generation's steps, in the order ga_step takes them: the subset (picked, samples, gravity,
// subset_gravity), its evaluation (acc, fitness), which ends with ga_rank (order, best, worst),
// the archive's snapshot when one is due, and the next population.
void ga_draw_subset(GaState& st);
void ga_evaluate(GaState& st);
void ga_rank(GaState& st);
[[nodiscard]] bool ga_archive_due(const GaState& st);
void ga_archive(GaState& st, const Genes& best);  // scores the batch once it is full
void ga_breed(GaState& st);
// ga_breed's roulette weights (weight) from the ranked fitness; returns their total.
float ga_roulette_weights(GaState& st);
// The gap to the next mutated gene (genes left unmutated), from the PRNG.
uint32_t ga_draw_gap(GaState& st);
// Scores the archive's waiting snapshots on the whole dataset.
void ga_score_pending(GaState& st);
// Runs up to max_generations more generations; true once all are done.
bool ga_step(GaState& st, uint32_t max_generations);
[[nodiscard]] inline bool ga_done(const GaState& st) {
  return st.running && st.generation >= st.settings.generations;
}
GaProgress ga_progress(const GaState& st);
// After the last generation: the best individual over the whole dataset, checked by
// check_solution.
[[nodiscard]] Status ga_finish(GaState& st, GaResult& out);

class GaRun {
 public:
  GaRun() = default;
  GaRun(const GaRun&) = delete;  // 15 KB: copied by mistake, never on purpose
  GaRun& operator=(const GaRun&) = delete;

  // The dataset must stay unchanged and alive until finish().
  [[nodiscard]] Status start(const Dataset& data, const Normalisation& norm, const GaSettings& s) {
    return ga_start(st_, data, norm, s);
  }

  // Runs up to max_generations more generations. Returns true once all are done.
  bool step(uint32_t max_generations) { return ga_step(st_, max_generations); }

  [[nodiscard]] bool done() const { return ga_done(st_); }
  GaProgress progress() const { return ga_progress(st_); }

  // After the last step: the best individual over the whole dataset, checked by check_solution.
  [[nodiscard]] Status finish(GaResult& out) { return ga_finish(st_, out); }

  void cancel() { st_.running = false; }

  // The reference of the centred dip sums (fitness.hpp), fixed by start(): the refinement
  // (refine.hpp) centres its own dip sums on it.
  float dip_ref() const { return st_.dip_ref; }

  // Replaces the scalar evaluator by a faster one that gives bit-identical results.
  void set_evaluator(PopulationEvaluator e) { st_.evaluator = e; }

  // Host only: every sample normalised and its gravity direction, precomputed with
  // dataset_normalised() and dataset_gravity() for the dataset and settings given to start()
  // (data.count entries each, alive until finish(); gravity may be null without the
  // accelerometer term). Gathering them is bit-identical to computing them per generation; the
  // board keeps only the int16 dataset in its RAM.
  void set_sample_table(const Vec3f* field, const Vec3f* gravity) {
    st_.field_table = field;
    st_.gravity_table = gravity;
  }

 private:
  GaState st_;
};

}  // namespace ahrs::core
