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
// Mutation gaps are drawn from a table of this many entries (see GaRun::draw_gap).
inline constexpr uint32_t kGapTable = 64;
// Archive snapshots are scored on the whole dataset in batches of this many (see archive_elite).
inline constexpr uint32_t kArchiveBatch = 16;
// Mutation gaps: the table of kGapTable thresholds is searched from a first guess looked up by the
// top 8 bits of the draw (see GaRun::draw_gap).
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
  float h0 = 0.1f;          // initial mutation step
  float tolerance = 0.018f; // t: the step reached at the last generation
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
  uint32_t generation;  // generations completed
  uint32_t generations; // of this many
  float best_fitness;   // best F on the last generation's subset
  float step;           // current mutation step h_i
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

class GaRun {
 public:
  GaRun() = default;
  GaRun(const GaRun&) = delete;  // pop_ and next_ point into the object itself
  GaRun& operator=(const GaRun&) = delete;

  // The dataset must stay unchanged and alive until finish().
  [[nodiscard]] Status start(const Dataset& data, const Normalisation& norm, const GaSettings& s);

  // Runs up to max_generations more generations. Returns true once all are done.
  bool step(uint32_t max_generations);

  [[nodiscard]] bool done() const { return running_ && generation_ >= settings_.generations; }
  GaProgress progress() const;

  // After the last step: the best individual over the whole dataset, checked by check_solution.
  [[nodiscard]] Status finish(GaResult& out);

  void cancel() { running_ = false; }

  // The reference of the centred dip sums (fitness.hpp), fixed by start(): the refinement
  // (refine.hpp) centres its own dip sums on it.
  float dip_ref() const { return dip_ref_; }

  // Replaces the scalar evaluator by a faster one that gives bit-identical results.
  void set_evaluator(PopulationEvaluator e) { evaluator_ = e; }

  // Host only: every sample normalised and its gravity direction, precomputed with
  // dataset_normalised() and dataset_gravity() for the dataset and settings given to start()
  // (data.count entries each, alive until finish(); gravity may be null without the
  // accelerometer term). Gathering them is bit-identical to computing them per generation; the
  // board keeps only the int16 dataset in its RAM.
  void set_sample_table(const Vec3f* field, const Vec3f* gravity) {
    table_ = field;
    gravity_table_ = gravity;
  }

 protected:
  // Protected, not private, for one reason: the host's fast engine (daemon/fastga, engine.hpp)
  // derives from GaRun and runs the same state through its own vectorised generation loop,
  // bit-identical to step(). Nothing is virtual, so the board pays nothing for it.
  void draw_subset();
  Accum fresh_accum() const;
  void evaluate();
  void full_fitness(const Genes* pop, uint32_t count, float* fitness);
  bool uses_dip() const { return dip_; }
  void archive_elite();
  void score_pending();
  uint32_t select_parent(uint32_t r16);
  uint32_t spin(uint32_t r16, float total) const;
  uint32_t draw_gap();
  void mutate(Genes& g, float h);
  void clamp(Genes& g) const;
  void rank();
  void breed();

  const Dataset* data_ = nullptr;
  Normalisation norm_{};
  float inv_scale_ = 1.0f;
  GaSettings settings_{};
  Pcg32 rng_{0, 0};
  float a_ = 0.0f;
  uint32_t generation_ = 0;
  bool running_ = false;
  PopulationEvaluator evaluator_ = evaluate_population_scalar;
  const Vec3f* table_ = nullptr;
  const Vec3f* gravity_table_ = nullptr;
  bool dip_ = false;            // accelerometer term on (weight > 0 and the data have one)
  uint32_t subset_gravity_ = 0;  // samples of the current subset with a gravity direction
  uint32_t data_gravity_ = 0;    // samples of the whole dataset with a gravity direction
  float dip_ref_ = 0.0f;         // reference of the centred dip sums (fitness.hpp)
  uint32_t until_mutation_ = 0;  // genes left before the next mutated one
  Genes archive_{};              // best elite scored on the whole dataset so far
  float archive_sse_ = 0.0f;
  bool has_archive_ = false;
  Genes pending_[kArchiveBatch];  // snapshots not yet scored
  uint32_t pending_count_ = 0;

  // Two generations' storage; pop_ and next_ point into it and swap after breeding (no copy).
  Genes generations_[2][kMaxPopulation];
  Genes* pop_ = generations_[0];
  Genes* next_ = generations_[1];
  float fitness_[kMaxPopulation];
  float weight_[kMaxPopulation];   // roulette weights, cumulative; the total past the population
  uint8_t order_[kMaxPopulation];  // the elite, best first (only `elite` entries are kept)
  float bound_[kGeneCount];        // |gene| bound per gene
  uint32_t best_ = 0;              // best and worst individual of the last evaluation
  uint32_t worst_ = 0;
  Vec3f samples_[kMaxSubset];     // the generation's subset, normalised
  Vec3f gravity_[kMaxSubset];     // and its gravity directions (accelerometer term only)
  Accum acc_[kMaxPopulation];
  uint32_t gap_cdf_[kGapTable];  // P(gap <= k) in units of 2^-32
  uint8_t gap_guess_[kGapGuess];  // smallest k with gap_cdf_[k] > b·2^24, for top byte b
  uint16_t stratum_[kMaxSubset + 1];  // first sample of each stratum of the subset draw
  uint16_t picked_[kMaxSubset];       // the generation's subset: sample indices
  Genes spare_{};                     // an odd population's last, dropped child
  uint8_t fitted_[kGeneCount];    // the genes fitted (gene_mask), in order
  uint32_t fitted_count_ = kGeneCount;
};

}  // namespace ahrs::core
