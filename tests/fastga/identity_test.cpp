// The host's fast GA must give the board's bits: same genes, normalisation and fitness for the
// same seed, settings and data, on every evaluator this CPU has, with and without the sample
// table. Several seeds and presets, odd population sizes (vector remainders) included.
#include <gtest/gtest.h>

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
  return out;
}

}  // namespace

TEST(FastGa, EveryEvaluatorGivesTheBoardsBits) {
  const auto evaluators = fastga::available_evaluators();
  ASSERT_GE(evaluators.size(), 1u);
  for (uint64_t data_seed : {1u, 2u, 3u}) {
    const auto d = test::paper_data(data_seed, data_seed == 3 ? 1000 : 4096);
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
        for (bool table : {false, true}) {
          core::GaResult got{};
          fastga::RunOptions o;
          o.evaluator = e;
          o.sample_table = table;
          ASSERT_EQ(fastga::run_ga(*d.data, n, c.settings, got, o), core::Status::ok);
          const std::string what = std::string(c.name) + "/" + e.name +
                                   (table ? "/table" : "") + "/data" +
                                   std::to_string(data_seed);
          EXPECT_EQ(std::memcmp(&got.genes, &ref.genes, sizeof ref.genes), 0) << what;
          EXPECT_EQ(std::memcmp(&got.norm, &ref.norm, sizeof ref.norm), 0) << what;
          EXPECT_EQ(std::memcmp(&got.fitness, &ref.fitness, sizeof ref.fitness), 0) << what;
        }
      }
    }
  }
}

TEST(FastGa, EvaluatorsAgreeBitForBitOnRandomPopulations) {
  // Directly on the evaluator: random genes (inside and outside the GA's bounds) and samples.
  core::Pcg32 rng(77, 1);
  std::vector<core::Genes> pop(64);
  std::vector<core::Vec3f> feats(300);
  for (int round = 0; round < 20; ++round) {
    for (auto& g : pop)
      for (float& v : g.s) v = (round % 2 ? 0.9f : 0.2f) * rng.symmetric();
    for (auto& f : feats)
      f = core::Vec3f{2 * rng.symmetric(), 2 * rng.symmetric(), 2 * rng.symmetric()};
    const uint32_t np = 1 + rng.below(64);
    std::vector<float> ref(np, 0.5f);
    core::evaluate_population_scalar(pop.data(), np, feats.data(), 300, ref.data());
    for (const auto& e : fastga::available_evaluators()) {
      std::vector<float> got(np, 0.5f);
      e.function(pop.data(), np, feats.data(), 300, got.data());
      EXPECT_EQ(std::memcmp(got.data(), ref.data(), np * sizeof(float)), 0)
          << e.name << " population " << np;
    }
  }
}
