// The host's fast GA must give the board's bits: same genes, normalisation and fitness for the
// same seed, settings and data, on every evaluator this CPU has, with and without the sample
// table. Several seeds and presets, odd population sizes (vector remainders) included.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <cmath>
#include <cstring>
#include <memory>

#include "ahrs/fastga/fastga.hpp"
#include "paper_data.hpp"

using namespace ahrs;

namespace {

struct Case {
  const char* name;
  core::GaSettings settings;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  core::GaSettings paper = core::preset_paper();
  paper.generations = 800;
  out.push_back({"paper", paper});
  core::GaSettings tournament = paper;
  tournament.selection = core::Selection::tournament;
  tournament.tournament_size = 3;
  tournament.seed = 9;
  out.push_back({"tournament", tournament});
  core::GaSettings odd = paper;  // 37 individuals: vectors of 16 or 8 plus a scalar remainder
  odd.population = 37;
  odd.subset = 100;
  odd.elite = 3;
  odd.seed = 1234567;
  out.push_back({"odd", odd});
  core::GaSettings big = paper;
  big.population = 64;
  big.subset = 256;
  big.archive_interval = 0;
  big.seed = 42;
  out.push_back({"big", big});
  core::GaSettings dip = paper;  // the accelerometer term
  dip.dip_weight = 1.0f;
  dip.seed = 17;
  out.push_back({"dip", dip});
  core::GaSettings dip_odd = odd;
  dip_odd.dip_weight = 3.0f;
  dip_odd.accel_tolerance = 0.05f;
  out.push_back({"dip-odd", dip_odd});
  // The noise-weighted form of the term (the default on-device method's GA).
  core::GaSettings weighted = dip;
  weighted.noise_weighted = true;
  weighted.seed = 19;
  out.push_back({"dip-weighted", weighted});
  core::GaSettings weighted_odd = dip_odd;
  weighted_odd.noise_weighted = true;
  out.push_back({"dip-odd-weighted", weighted_odd});
  // For the engine (daemon/fastga engine.hpp, at most 32 bred): an odd population whose last
  // child is bred and dropped, an odd elite, a subset that is the whole dataset, no mutation,
  // always and never crossover, a reduced gene mask, the accelerometer term on all of these.
  core::GaSettings odd31 = paper;
  odd31.population = 31;
  odd31.elite = 3;
  odd31.seed = 31;
  out.push_back({"odd31", odd31});
  core::GaSettings small = paper;
  small.population = 7;
  small.elite = 1;
  small.subset = 256;  // data set 4 has 256 samples: the subset is the whole set there
  small.seed = 5;
  out.push_back({"small-all", small});
  core::GaSettings no_mutation = paper;
  no_mutation.mutation_probability = 0.0f;
  no_mutation.crossover_probability = 1.0f;
  no_mutation.seed = 77;
  out.push_back({"no-mutation", no_mutation});
  core::GaSettings masked = paper;
  masked.crossover_probability = 0.0f;
  masked.gene_mask = (1u << core::kDx0) | (1u << core::kDx1) | (1u << core::kK00) |
                     (1u << core::kK10) | (1u << core::kK11);
  masked.mutation_probability = 0.3f;
  masked.seed = 8;
  out.push_back({"masked", masked});
  core::GaSettings dip31 = odd31;
  dip31.dip_weight = 2.0f;
  dip31.seed = 3131;
  out.push_back({"dip-odd31", dip31});
  // Bounds so tight that every individual scores the same: the roulette total is 0, and the
  // engine must hand those generations to the core's ga_breed (it draws differently there).
  core::GaSettings flat = paper;
  flat.generations = 60;
  flat.bounds = core::GeneBounds{1e-30f, 1e-30f, 1e-30f};
  flat.elite = 0;  // else the identity, first of equals, is kept and the result hides the draws
  flat.seed = 4;
  out.push_back({"flat", flat});
  return out;
}

// Accelerometer readings for the identity test: unit vectors of 1 g with noise, some too far from
// 1 g (excluded) and some zero (marked as moving). Any values serve: only the bits are compared.
void add_accelerometer(core::Dataset& d, uint64_t seed) {
  core::Pcg32 rng(seed, 5);
  d.acc_scale = 1.0f / 16384.0f;
  for (uint32_t i = 0; i < d.count; ++i) {
    float v[3] = {rng.symmetric(), rng.symmetric(), rng.symmetric()};
    const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 1e-3f;
    const float g = i % 17 == 0 ? 1.3f : 1.0f + 0.02f * rng.symmetric();
    for (int j = 0; j < 3; ++j)
      d.samples[i].acc[j] = i % 23 == 0 ? 0 : static_cast<int16_t>(16384.0f * g * v[j] / len);
  }
}

}  // namespace

TEST(FastGa, EveryEvaluatorGivesTheBoardsBits) {
  const auto evaluators = fastga::available_evaluators();
  ASSERT_GE(evaluators.size(), 1u);
  // The engine needs AVX-512F, as the avx512 evaluator does: with it, the engine must run for
  // the roulette cases; without it, the output says that this path went unchecked.
  const bool avx512 = std::any_of(evaluators.begin(), evaluators.end(), [](const auto& e) {
    return std::string(e.name) == "avx512";
  });
  int engine_runs = 0;
  // Sizes: 4096 (strata of 64), 1000 (uneven strata), 256 (a subset that is the whole set),
  // 4032 (strata of 63, where the subset draw's below16 rejects now and then: 65536 % 63 = 16).
  const uint32_t sizes[] = {0, 4096, 4096, 1000, 256, 4032};
  for (uint64_t data_seed : {1u, 2u, 3u, 4u, 5u}) {
    auto d = test::paper_data(data_seed, sizes[data_seed]);
    add_accelerometer(*d.data, data_seed);
    core::Normalisation n{};
    ASSERT_EQ(core::normalise_sphere_fit(*d.data, n), core::Status::ok);
    for (const Case& c : cases()) {
      // The reference: the core exactly as the board runs it (scalar, no table).
      core::GaResult ref{};
      {
        auto ga = std::make_unique<core::GaRun>();
        ASSERT_EQ(ga->start(*d.data, n, c.settings), core::Status::ok);
        while (!ga->step(97)) {
        }
        ASSERT_EQ(ga->finish(ref), core::Status::ok) << c.name;
      }
      for (const auto& e : evaluators) {
        for (int path = 0; path < 3; ++path) {  // no table, table, table and engine
          const bool table = path > 0;
          core::GaResult got{};
          fastga::RunOptions o;
          o.evaluator = e;
          o.sample_table = table;
          o.engine = path == 2;
          // The engine replaces the evaluator for the search: once is enough.
          if (o.engine && (&e != &evaluators.back() || !fastga::uses_engine(c.settings, o)))
            continue;
          ASSERT_EQ(fastga::run_ga(*d.data, n, c.settings, got, o), core::Status::ok);
          if (o.engine) ++engine_runs;
          const std::string what = std::string(c.name) + "/" + e.name +
                                   (table ? "/table" : "") + (o.engine ? "/engine" : "") +
                                   "/data" + std::to_string(data_seed);
          EXPECT_EQ(std::memcmp(&got.genes, &ref.genes, sizeof ref.genes), 0) << what;
          EXPECT_EQ(std::memcmp(&got.norm, &ref.norm, sizeof ref.norm), 0) << what;
          EXPECT_EQ(std::memcmp(&got.fitness, &ref.fitness, sizeof ref.fitness), 0) << what;
        }
      }
    }
  }
  RecordProperty("engine_runs", engine_runs);
  if (avx512) {
    EXPECT_GT(engine_runs, 0) << "AVX-512F is here but the engine never ran";
  } else {
    std::printf("[   NOTE   ] this CPU has no AVX-512F: the host engine's bit-identity was NOT "
                "checked here (evaluators only)\n");
  }
}

TEST(FastGa, EvaluatorsAgreeBitForBitOnRandomPopulations) {
  // Directly on the evaluator: random genes (inside and outside the GA's bounds) and samples.
  core::Pcg32 rng(77, 1);
  std::vector<core::Genes> pop(64);
  std::vector<core::Vec3f> feats(300), grav(300);
  for (int round = 0; round < 20; ++round) {
    for (auto& g : grav) g = core::Vec3f{rng.symmetric(), rng.symmetric(), rng.symmetric()};
    for (auto& g : pop)
      for (float& v : g.s) v = (round % 2 ? 0.9f : 0.2f) * rng.symmetric();
    for (auto& f : feats)
      f = core::Vec3f{2 * rng.symmetric(), 2 * rng.symmetric(), 2 * rng.symmetric()};
    const uint32_t np = 1 + rng.below(64);
    const core::Vec3f* gravity = round % 3 == 0 ? nullptr : grav.data();
    core::Accum start{0.5f, 0.25f, 0.125f, 0.7f};
    start.t0 = 0.0625f;
    start.weighted = round % 4 >= 2;  // the noise-weighted form, with gravity and without
    std::vector<core::Accum> ref(np, start);
    core::evaluate_population_scalar(pop.data(), np, feats.data(), gravity, 300, ref.data());
    for (const auto& e : fastga::available_evaluators()) {
      std::vector<core::Accum> got(np, start);
      e.function(pop.data(), np, feats.data(), gravity, 300, got.data());
      for (uint32_t i = 0; i < np; ++i) {
        const core::Accum &a = got[i], &b = ref[i];
        const float ga[] = {a.sse, a.s1, a.s2, a.ref, a.t0}, gb[] = {b.sse, b.s1, b.s2, b.ref, b.t0};
        EXPECT_EQ(std::memcmp(ga, gb, sizeof ga), 0)
            << e.name << " population " << np << " individual " << i
            << (gravity ? " with gravity" : "") << (start.weighted ? " weighted" : "");
        EXPECT_EQ(a.weighted, b.weighted);
      }
    }
  }
}
