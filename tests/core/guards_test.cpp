#include <gtest/gtest.h>

#include <set>
#include <string>

#include "ahrs/core/ga.hpp"
#include "ahrs/core/status.hpp"
#include "paper_data.hpp"

using namespace ahrs::core;

namespace {
struct Fixture {
  ahrs::test::PaperData d = ahrs::test::paper_data(11);
  Normalisation n{};
  Genes solution{};
  Fixture() {
    EXPECT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
    GaSettings s = preset_paper();
    s.generations = 1500;
    auto ga = std::make_unique<GaRun>();
    EXPECT_EQ(ga->start(*d.data, n, s), Status::ok);
    while (!ga->step(500)) {
    }
    GaResult r{};
    EXPECT_EQ(ga->finish(r), Status::ok);
    solution = r.genes;
  }
};

// Negating both I - K and ΔX: k_ii -> 2 - k_ii, k_ij -> -k_ij, Δx -> -Δx.
Genes mirror(const Genes& g) {
  Genes m = g;
  for (int j : {kDx0, kDx1, kDx2, kK10, kK20, kK21}) m.s[j] = -g.s[j];
  for (int j : {kK00, kK11, kK22}) m.s[j] = 2.0f - g.s[j];
  return m;
}
}  // namespace

TEST(Guards, TheMirrorHasTheSameFitnessAndIsRejected) {
  Fixture f;
  EXPECT_EQ(check_solution(f.solution, *f.d.data, f.n), Status::ok);
  const Genes m = mirror(f.solution);
  const FitnessSummary a = dataset_fitness(f.solution, *f.d.data, f.n);
  const FitnessSummary b = dataset_fitness(m, *f.d.data, f.n);
  EXPECT_NEAR(a.sse, b.sse, 1e-3 * a.sse);  // equal fitness: fitness alone cannot tell
  EXPECT_EQ(check_solution(m, *f.d.data, f.n), Status::mirror_solution);
}

TEST(Guards, ANearlySingularCorrectionIsDegenerate) {
  Fixture f;
  Genes g = f.solution;
  g.s[kK22] = 0.97f;  // 1 - k22 = 0.03: the z axis is squashed flat
  EXPECT_EQ(check_solution(g, *f.d.data, f.n), Status::degenerate_solution);
}

TEST(Guards, EverySampleCorrectedToOnePointIsDegenerate) {
  Fixture f;
  // A small I - K with a large offset maps the whole sphere close to one point at unit distance:
  // a fitness near zero's worth of spread, but no calibration.
  Genes g{};
  g.s[kK00] = g.s[kK11] = g.s[kK22] = 0.9f;
  g.s[kDx0] = -1.0f;
  EXPECT_EQ(check_solution(g, *f.d.data, f.n), Status::degenerate_solution);
}

TEST(Guards, NonFiniteGenesAreRejected) {
  Fixture f;
  Genes g = f.solution;
  g.s[kK10] = NAN;
  EXPECT_EQ(check_solution(g, *f.d.data, f.n), Status::not_finite);
}

TEST(Guards, BoundsKeepTheGaAwayFromTheMirror) {
  // Whatever the seed, the GA's result has a positive diagonal of I - K.
  auto d = ahrs::test::paper_data(12, 1000);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    GaSettings s = preset_paper();
    s.generations = 300;
    s.seed = seed;
    auto ga = std::make_unique<GaRun>();
    ASSERT_EQ(ga->start(*d.data, n, s), Status::ok);
    while (!ga->step(1000)) {
    }
    GaResult r{};
    ASSERT_EQ(ga->finish(r), Status::ok);
    for (int j : {kK00, kK11, kK22}) EXPECT_LE(r.genes.s[j], s.bounds.gain);
  }
}

// The status table: every status has its own identifier and sentence, and a value outside the
// enum gets the documented fallbacks rather than a null pointer.
TEST(Guards, EveryStatusHasItsOwnNameAndText) {
  std::set<std::string> names, texts;
  for (int v = 0; v <= static_cast<int>(Status::out_of_bounds); ++v) {
    const auto s = static_cast<Status>(v);
    EXPECT_TRUE(names.insert(status_name(s)).second) << v;
    EXPECT_TRUE(texts.insert(status_text(s)).second) << v;
  }
  EXPECT_STREQ(status_name(Status::mirror_solution), "mirror_solution");
  EXPECT_STREQ(status_name(static_cast<Status>(200)), "unknown");
  EXPECT_STREQ(status_text(static_cast<Status>(200)), "unknown status");
}
