#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>
#include <algorithm>

#include "ahrs/core/ga.hpp"
#include "convert.hpp"
#include "paper_data.hpp"

using namespace ahrs::core;
using ahrs::test::paper_data;

namespace {

struct Outcome {
  Status status;
  GaResult result;
};

Outcome run_ga(const Dataset& d, const GaSettings& s, uint32_t slice = 100000) {
  Normalisation n{};
  Outcome out{};
  out.status = normalise_sphere_fit(d, n);
  if (out.status != Status::ok) return out;
  auto ga = std::make_unique<GaRun>();
  out.status = ga->start(d, n, s);
  if (out.status != Status::ok) return out;
  while (!ga->step(slice)) {
  }
  out.status = ga->finish(out.result);
  return out;
}

GaSettings paper(uint64_t seed, uint32_t generations = 7500) {
  GaSettings s = preset_paper();
  s.seed = seed;
  s.generations = generations;
  return s;
}

}  // namespace

TEST(Ga, PaperPresetIsTable1) {
  const GaSettings s = preset_paper();
  EXPECT_EQ(s.population, 32u);
  EXPECT_EQ(s.subset, 64u);
  EXPECT_EQ(s.generations, 7500u);
  EXPECT_EQ(s.elite, 2u);
  EXPECT_FLOAT_EQ(s.mutation_probability, 1.0f / 9.0f);
  EXPECT_FLOAT_EQ(s.crossover_probability, 0.8f);
  EXPECT_FLOAT_EQ(s.h0, 0.1f);
  EXPECT_EQ(s.selection, Selection::roulette);
  EXPECT_EQ(validate(s), Status::ok);
}

TEST(Ga, DecayConstantIsThePapersAndTheStepEndsAtTheTolerance) {
  const GaSettings s = preset_paper();
  const float a = decay_constant(s);
  EXPECT_NEAR(a, 1646.3, 0.1);  // a = 0.018·7500/(0.1 - 0.018)
  EXPECT_FLOAT_EQ(mutation_step(s.h0, a, 0), 0.1f);
  EXPECT_NEAR(mutation_step(s.h0, a, s.generations), s.tolerance, 1e-6);
  // Hyperbolic: halfway through, the step is already well below the linear schedule's.
  EXPECT_LT(mutation_step(s.h0, a, s.generations / 2), 0.5f * (s.h0 + s.tolerance));
}

TEST(Ga, RejectsSettingsOutOfRange) {
  const GaSettings good = preset_paper();
  auto bad = [&](auto change) {
    GaSettings s = good;
    change(s);
    return validate(s) == Status::invalid_settings;
  };
  EXPECT_TRUE(bad([](GaSettings& s) { s.population = 3; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.population = kMaxPopulation + 1; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.elite = 31; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.subset = 8; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.subset = kMaxSubset + 1; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.generations = 0; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.mutation_probability = 1.5f; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.mutation_probability = 1e-5f; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.crossover_probability = -0.1f; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.h0 = 0.0f; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.tolerance = 0.2f; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.bounds.gain = 1.0f; }));  // would allow a mirror
  EXPECT_TRUE(bad([](GaSettings& s) { s.selection = Selection::tournament; s.tournament_size = 1; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.archive_interval = 10000; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.gene_mask = 0; }));
  EXPECT_TRUE(bad([](GaSettings& s) { s.gene_mask = 0x3ff; }));  // a tenth gene
  auto d = paper_data(1, 100);
  GaSettings s = good;
  s.population = 2;
  GaRun ga;
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
  EXPECT_EQ(ga.start(*d.data, n, s), Status::invalid_settings);
  GaResult r{};
  EXPECT_EQ(ga.finish(r), Status::not_running);
}

TEST(Ga, SameSeedGivesIdenticalBitsWhateverTheSlicing) {
  auto d = paper_data(2);
  const Outcome a = run_ga(*d.data, paper(5, 1500));
  const Outcome b = run_ga(*d.data, paper(5, 1500), 7);  // cooperative slices of 7 generations
  ASSERT_EQ(a.status, Status::ok);
  ASSERT_EQ(b.status, Status::ok);
  EXPECT_EQ(std::memcmp(&a.result.genes, &b.result.genes, sizeof a.result.genes), 0);
  EXPECT_EQ(std::memcmp(&a.result.norm, &b.result.norm, sizeof a.result.norm), 0);
  EXPECT_EQ(std::memcmp(&a.result.fitness, &b.result.fitness, sizeof a.result.fitness), 0);
  EXPECT_EQ(a.result.generations, 1500u);
  EXPECT_EQ(a.result.seed, 5u);
}

TEST(Ga, OtherSeedsGiveOtherButCloseSolutions) {
  auto d = paper_data(3);
  const Outcome a = run_ga(*d.data, paper(1));
  const Outcome b = run_ga(*d.data, paper(2));
  ASSERT_EQ(a.status, Status::ok);
  ASSERT_EQ(b.status, Status::ok);
  EXPECT_NE(std::memcmp(&a.result.genes, &b.result.genes, sizeof a.result.genes), 0);
  // Close: within 0.02 in normalised units at the paper's noise (σ = 0.024; the paper's own GA
  // errors were 0.015-0.082). Over 12 seeds the measured range is about 0.01 (bench/README.md).
  for (int j = 0; j < kGeneCount; ++j)
    EXPECT_NEAR(a.result.genes.s[j], b.result.genes.s[j], 0.02) << "gene " << j;
}

TEST(Ga, PaperPresetReachesTheNoiseFloorOnThePapersData) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    auto d = paper_data(seed);
    const Outcome r = run_ga(*d.data, paper(seed));
    ASSERT_EQ(r.status, Status::ok);
    // The true correction: K = I/6, ΔX = 5/12 (in units of the field, here the input units).
    Genes truth_in_norm{};
    {
      // Express the truth in the GA's normalised units: A_n = A·s·u, ΔX_n = ΔX - A·c·u.
      const double a = (1.0 - 1.0 / 6.0) * r.result.norm.scale * d.unit;
      for (int j = 0; j < 3; ++j)
        truth_in_norm.s[j] = static_cast<float>(5.0 / 12.0 - (1.0 - 1.0 / 6.0) *
                                                                 r.result.norm.centre[j] * d.unit);
      truth_in_norm.s[kK00] = truth_in_norm.s[kK11] = truth_in_norm.s[kK22] =
          static_cast<float>(1.0 - a);
    }
    const FitnessSummary floor = dataset_fitness(truth_in_norm, *d.data, r.result.norm);
    EXPECT_LE(r.result.fitness.mean_abs, 1.10f * floor.mean_abs) << "seed " << seed;
    EXPECT_NEAR(r.result.fitness.rms, std::sqrt(r.result.fitness.sse / 4096), 1e-6);
    // And the parameters themselves, converted back, are close to the truth.
    const auto c = ahrs::test::to_field_units(r.result.genes, r.result.norm, d.unit, d.field);
    EXPECT_LT(ahrs::test::max_paper_error(c), 0.015) << "seed " << seed;
  }
}

TEST(Ga, RawUnitDataCalibratesAsWellAsUnitData) {
  // The same physical data as µT (field 48, 0.01 µT per count) and as counts (field 2000).
  const auto unit = paper_data(4, 4096, 0.024, 1.0, 1e-4);
  const auto micro = paper_data(4, 4096, 0.024, 48.0, 0.01);
  const auto counts = paper_data(4, 4096, 0.024, 2000.0, 1.0);
  double errs[3];
  int k = 0;
  for (const auto* d : {&unit, &micro, &counts}) {
    const Outcome r = run_ga(*d->data, paper(4));
    ASSERT_EQ(r.status, Status::ok);
    errs[k++] = ahrs::test::max_paper_error(
        ahrs::test::to_field_units(r.result.genes, r.result.norm, d->unit, d->field));
  }
  EXPECT_LT(errs[0], 0.015);
  EXPECT_LT(errs[1], 0.015);
  EXPECT_LT(errs[2], 0.015);
}

// The paper's distortion has no misalignment (K = I/6): a model without the three misalignment
// genes fits it as well, and the genes left out stay exactly +0 in the result.
TEST(Ga, ReducedModelFitsOnlyTheMaskedGenes) {
  auto d = paper_data(4);
  GaSettings s = paper(4, 3000);
  s.gene_mask = static_cast<uint16_t>(kAllGenes & ~((1u << kK10) | (1u << kK20) | (1u << kK21)));
  ASSERT_EQ(validate(s), Status::ok);
  const Outcome r = run_ga(*d.data, s);
  ASSERT_EQ(r.status, Status::ok);
  for (int j : {kK10, kK20, kK21}) {
    const float v = r.result.genes.s[j];
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    EXPECT_EQ(bits, 0u) << "gene " << j;
  }
  for (int j : {kDx0, kDx1, kDx2, kK00, kK11, kK22}) EXPECT_NE(r.result.genes.s[j], 0.0f) << j;
  EXPECT_LT(ahrs::test::max_paper_error(
                ahrs::test::to_field_units(r.result.genes, r.result.norm, d.unit, d.field)),
            0.03);
}

TEST(Ga, ArchiveOffIsThePapersSchemeAndStillConverges) {
  auto d = paper_data(5);
  GaSettings s = paper(5);
  s.archive_interval = 0;
  const Outcome r = run_ga(*d.data, s);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_LT(ahrs::test::max_paper_error(
                ahrs::test::to_field_units(r.result.genes, r.result.norm, d.unit, d.field)),
            0.03);
}

TEST(Ga, TournamentSelectionAlsoConverges) {
  auto d = paper_data(6);
  GaSettings s = paper(6);
  s.selection = Selection::tournament;
  s.tournament_size = 2;
  const Outcome r = run_ga(*d.data, s);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_LT(ahrs::test::max_paper_error(
                ahrs::test::to_field_units(r.result.genes, r.result.norm, d.unit, d.field)),
            0.015);
}

TEST(Ga, ProgressReportsGenerationsAndADecayingStep) {
  auto d = paper_data(7, 1000);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
  auto ga = std::make_unique<GaRun>();
  ASSERT_EQ(ga->start(*d.data, n, paper(7, 200)), Status::ok);
  EXPECT_FALSE(ga->step(50));
  const GaProgress p = ga->progress();
  EXPECT_EQ(p.generation, 50u);
  EXPECT_EQ(p.generations, 200u);
  EXPECT_GT(p.best_fitness, 0.0f);
  EXPECT_LT(p.step, 0.1f);
  EXPECT_FALSE(ga->done());
  ga->cancel();
  EXPECT_FALSE(ga->step(1000));
  GaResult r{};
  EXPECT_EQ(ga->finish(r), Status::not_running);
}

namespace {

// What the GA's evaluator is handed, recorded by a PopulationEvaluator that forwards to the
// board's scalar one (the hook is a plain function pointer, hence the file-scope state).
struct EvaluatorCalls {
  std::vector<std::vector<Vec3f>> fields;  // the samples of every call
  std::vector<Genes> last_population;
  std::vector<float> last_sse;
};
EvaluatorCalls g_calls;

void recording_evaluator(const Genes* pop, uint32_t n_pop, const Vec3f* field,
                         const Vec3f* gravity, uint32_t n, Accum* acc) {
  evaluate_population_scalar(pop, n_pop, field, gravity, n, acc);
  g_calls.fields.emplace_back(field, field + n);
  g_calls.last_population.assign(pop, pop + n_pop);
  g_calls.last_sse.clear();
  for (uint32_t i = 0; i < n_pop; ++i) g_calls.last_sse.push_back(acc[i].sse);
}

bool vec_less(const Vec3f& a, const Vec3f& b) {
  return std::memcmp(&a, &b, sizeof a) < 0;
}

}  // namespace

TEST(Ga, SubsetAsLargeAsTheDatasetUsesEverySample) {
  auto d = paper_data(8, 200);
  GaSettings s = paper(8, 300);
  s.subset = 200;
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
  std::vector<Vec3f> all(200);
  dataset_normalised(*d.data, n, all.data());
  std::sort(all.begin(), all.end(), vec_less);

  g_calls = {};
  auto ga = std::make_unique<GaRun>();
  ASSERT_EQ(ga->start(*d.data, n, s), Status::ok);
  ga->set_evaluator(recording_evaluator);
  while (!ga->step(50)) {
  }
  GaResult res{};
  EXPECT_EQ(ga->finish(res), Status::ok);
  // Every call sees each of the 200 samples exactly once: the generations' subsets and the
  // archive's whole-dataset scoring alike.
  ASSERT_GE(g_calls.fields.size(), 300u);
  for (std::vector<Vec3f>& f : g_calls.fields) {
    ASSERT_EQ(f.size(), 200u);
    std::sort(f.begin(), f.end(), vec_less);
    ASSERT_EQ(std::memcmp(f.data(), all.data(), 200 * sizeof(Vec3f)), 0);
  }
  // So the fitness the GA ranks by is the whole dataset's (up to the order of the sum).
  ASSERT_FALSE(g_calls.last_population.empty());
  for (size_t i = 0; i < g_calls.last_population.size(); ++i) {
    const float whole = dataset_fitness(g_calls.last_population[i], *d.data, n).sse;
    EXPECT_NEAR(g_calls.last_sse[i], whole, 1e-5f * whole) << "individual " << i;
  }
  s.subset = 201;
  EXPECT_EQ(run_ga(*d.data, s).status, Status::too_few_samples);
}

namespace {

// Individual × sample visits of the whole-dataset scoring at the GA's end.
uint64_t g_visits = 0;
void counting(const Genes* p, uint32_t n, const Vec3f* f, const Vec3f* g, uint32_t k, Accum* a) {
  g_visits += static_cast<uint64_t>(n) * k;
  evaluate_population_scalar(p, n, f, g, k, a);
}

}  // namespace

TEST(Ga, ElitesOnlyFinalScoringScoresTheEliteAloneOnTheWholeDataset) {
  const auto pd = paper_data(2);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*pd.data, n), Status::ok);
  uint64_t visits[2] = {0, 0};
  GaResult r[2]{};
  for (int mode = 0; mode < 2; ++mode) {
    GaSettings s = paper(5, 60);
    s.archive_interval = 0;  // the end's scoring alone
    s.final_scoring = mode == 0 ? FinalScoring::population : FinalScoring::elite;
    auto ga = std::make_unique<GaRun>();
    ASSERT_EQ(ga->start(*pd.data, n, s), Status::ok);
    while (!ga->step(1000)) {
    }
    g_visits = 0;
    ga->set_evaluator(counting);
    ASSERT_EQ(ga->finish(r[mode]), Status::ok);
    visits[mode] = g_visits;
  }
  EXPECT_EQ(visits[0], 32u * pd.data->count);
  EXPECT_EQ(visits[1], 2u * pd.data->count);
  // The elite's best is no worse than the best of everyone on the last generation's subset,
  // and on this run the two ends pick the same individual.
  EXPECT_EQ(std::memcmp(r[0].genes.s, r[1].genes.s, sizeof r[0].genes.s), 0);
  GaSettings bad = preset_paper();
  bad.final_scoring = static_cast<FinalScoring>(2);
  EXPECT_EQ(validate(bad), Status::invalid_settings);
}
