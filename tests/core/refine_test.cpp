// The board's float32 refinement (refine.hpp) against the host's double-precision lm on the same
// objective: the same minimum, from the GA's answer, within a few float roundings.
#include "ahrs/core/refine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ahrs/core/ga.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "paper_data.hpp"
#include "tilted_data.hpp"

namespace core = ahrs::core;
namespace est = ahrs::est;

namespace {

struct Host {
  std::vector<est::Vec3d> samples, gravity;
};

Host host_samples(const core::Dataset& d, const core::Normalisation& n, float tolerance) {
  Host h;
  const float inv = 1.0f / n.scale;
  for (uint32_t i = 0; i < d.count; ++i) {
    const core::Vec3f v = core::normalised(n, inv, d.samples[i]);
    h.samples.push_back({v.x, v.y, v.z});
    const core::Vec3f g = core::gravity_direction(d, i, tolerance);
    h.gravity.push_back({g.x, g.y, g.z});
  }
  return h;
}

// The host's lm on the board's noise-weighted accelerometer term: the optimum the refinement
// and the weighted GA are measured against.
est::Fit noise_weighted_lm(const Host& h, float dip_weight) {
  est::LmOptions o;
  o.gravity = h.gravity;
  o.dip_weight = dip_weight;
  o.noise_weighted = true;
  return est::fit_lm(h.samples, o);
}

double max_difference(const core::Genes& g, const est::Genes9& h) {
  double worst = 0;
  for (int i = 0; i < core::kGeneCount; ++i)
    worst = std::max(worst, std::abs(static_cast<double>(g.s[i]) - h[i]));
  return worst;
}

core::GaResult run_ga(const core::Dataset& d, const core::Normalisation& n,
                      const core::GaSettings& s, float* dip_ref = nullptr) {
  static core::GaRun ga;  // 15 KB: not on the stack
  EXPECT_EQ(ga.start(d, n, s), core::Status::ok);
  while (!ga.step(100)) {
  }
  if (dip_ref) *dip_ref = ga.dip_ref();
  core::GaResult r{};
  EXPECT_EQ(ga.finish(r), core::Status::ok);
  return r;
}

core::RefineResult refine(const core::Dataset& d, const core::Normalisation& n,
                          const core::Genes& start, const core::RefineSettings& s,
                          uint32_t slice = 1u << 30) {
  core::RefineRun run;
  EXPECT_EQ(run.start(d, n, start, s), core::Status::ok);
  uint32_t slices = 0;
  while (!run.step(slice)) ++slices;
  core::RefineResult r;
  EXPECT_EQ(run.finish(r), core::Status::ok);
  return r;
}

bool same_bits(const core::RefineResult& a, const core::RefineResult& b) {
  return std::memcmp(a.genes.s, b.genes.s, sizeof a.genes.s) == 0 &&
         std::memcmp(&a.objective, &b.objective, sizeof a.objective) == 0 &&
         a.iterations == b.iterations;
}

}  // namespace

TEST(Refine, ReachesTheHostLmOptimumOfTheMagnitudeFitness) {
  const auto pd = ahrs::test::paper_data(3);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*pd.data, n), core::Status::ok);
  core::GaSettings gs = core::preset_paper();
  gs.generations = 300;
  const core::GaResult ga = run_ga(*pd.data, n, gs);
  const core::RefineResult r = refine(*pd.data, n, ga.genes, core::RefineSettings{});
  const Host h = host_samples(*pd.data, n, 0.1f);
  const est::Fit lm = est::fit_lm(h.samples, est::LmOptions{});
  ASSERT_TRUE(lm.ok()) << lm.why();
  const double before = max_difference(ga.genes, lm.genes);
  const double after = max_difference(r.genes, lm.genes);
  std::printf("paper data: GA (300 generations) %.2e from lm, refined %.2e, %u trials, F %.6f -> %.6f\n",
              before, after, r.iterations, r.start_objective, r.objective);
  EXPECT_LT(after, 2e-5);
  EXPECT_GT(before, 10 * after);
  EXPECT_LT(r.objective, r.start_objective);
  EXPECT_LE(r.iterations, core::RefineSettings{}.iterations);
}

TEST(Refine, ReachesTheHostNoiseWeightedLmOptimumWithTheAccelerometerTerm) {
  const ahrs::test::TiltedBoard board;
  for (double envelope : {30.0, 15.0}) {
    const auto d = board.manoeuvre(envelope, 5);
    core::Normalisation n{};
    ASSERT_EQ(core::normalise_sphere_fit(*d, n), core::Status::ok);
    core::GaSettings gs = core::preset_paper();
    gs.generations = 600;
    gs.dip_weight = 64.0f;
    float ref = 0;
    const core::GaResult ga = run_ga(*d, n, gs, &ref);
    core::RefineSettings rs;
    rs.dip_weight = gs.dip_weight;
    rs.accel_tolerance = gs.accel_tolerance;
    rs.dip_ref = ref;
    const core::RefineResult r = refine(*d, n, ga.genes, rs);
    const Host h = host_samples(*d, n, gs.accel_tolerance);
    const est::Fit lm = noise_weighted_lm(h, gs.dip_weight);
    ASSERT_TRUE(lm.ok()) << lm.why();
    const double after = max_difference(r.genes, lm.genes);
    std::printf("+-%.0f deg: GA %.2e from noise-weighted lm, refined %.2e (%u trials); heading "
                "RMS GA %.3f deg, refined %.3f deg\n",
                envelope, max_difference(ga.genes, lm.genes), after, r.iterations,
                board.heading_rms(ga.genes, n, envelope), board.heading_rms(r.genes, n, envelope));
    EXPECT_LT(after, 1e-4) << envelope;
    EXPECT_LT(r.objective, r.start_objective);
  }
}

// The GA's noise-weighted accelerometer term (GaSettings::noise_weighted) is the refinement's
// objective: over the whole dataset the GA's weighted fitness equals RefineRun::objective at the
// same genes to the float sums' rounding, and the GA alone then ends nearer the noise-weighted
// lm optimum, and points better, than the GA on the plain term, whose minimum is pulled towards
// a smaller A.
TEST(Refine, TheWeightedGaMinimisesTheRefinementsObjective) {
  const ahrs::test::TiltedBoard board;
  const auto d = board.manoeuvre(30.0, 5);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*d, n), core::Status::ok);
  core::GaSettings plain = core::preset_paper();
  plain.generations = 1500;
  plain.dip_weight = 64.0f;
  core::GaSettings weighted = plain;
  weighted.noise_weighted = true;
  float ref = 0;
  const core::GaResult gw = run_ga(*d, n, weighted, &ref);
  const core::GaResult gp = run_ga(*d, n, plain);
  core::RefineSettings rs;
  rs.dip_weight = weighted.dip_weight;
  rs.accel_tolerance = weighted.accel_tolerance;
  rs.dip_ref = ref;
  for (const core::Genes& g : {gw.genes, gp.genes, core::Genes{}}) {
    const float ga_form = core::dataset_fitness_centred(g, *d, n, weighted.dip_weight,
                                                        weighted.accel_tolerance, ref, true)
                              .total;
    const float refine_form = core::RefineRun::objective(g, *d, n, rs);
    EXPECT_NEAR(ga_form, refine_form, 1e-4 * refine_form);
  }
  EXPECT_EQ(gw.fitness.total, core::dataset_fitness_centred(gw.genes, *d, n, weighted.dip_weight,
                                                            weighted.accel_tolerance, ref, true)
                                  .total);
  const Host h = host_samples(*d, n, weighted.accel_tolerance);
  const est::Fit lm = noise_weighted_lm(h, weighted.dip_weight);
  ASSERT_TRUE(lm.ok()) << lm.why();
  const double hw = board.heading_rms(gw.genes, n, 30.0), hp = board.heading_rms(gp.genes, n, 30.0);
  std::printf("+-30 deg: GA weighted %.2e from noise-weighted lm, heading %.3f deg; plain %.2e, "
              "%.3f deg\n",
              max_difference(gw.genes, lm.genes), hw, max_difference(gp.genes, lm.genes), hp);
  EXPECT_LT(max_difference(gw.genes, lm.genes), max_difference(gp.genes, lm.genes));
  EXPECT_LT(hw, hp);
}

// The default on-device method: kOnboardGenerations of GA (its end scoring the elite alone), then
// the refinement. From the GA's answer Gauss-Newton converges in two or three steps; a pass is
// about 500-1000 instructions per sample on the board, so every trial more is a cost.
TEST(Refine, TheOnDeviceMethodConvergesInAFewTrials) {
  const auto pd = ahrs::test::paper_data(3);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*pd.data, n), core::Status::ok);
  core::GaSettings gs = core::preset_paper();
  gs.generations = core::kOnboardGenerations;
  gs.final_scoring = core::FinalScoring::elite;
  core::GaResult ga = run_ga(*pd.data, n, gs);
  core::RefineResult r;
  ASSERT_EQ(core::refine_ga_result(*pd.data, gs, core::kOnboardRefineIterations, core::Status::ok,
                                   ga, r),
            core::Status::ok);
  const Host h = host_samples(*pd.data, n, 0.1f);
  const est::Fit lm = est::fit_lm(h.samples, est::LmOptions{});
  ASSERT_TRUE(lm.ok()) << lm.why();
  std::printf("paper data, on-device method: %.2e from lm after %u trials (%u accepted)\n",
              max_difference(r.genes, lm.genes), r.iterations, r.accepted);
  EXPECT_LT(max_difference(r.genes, lm.genes), 2e-5);
  EXPECT_LE(r.iterations, 4u);
}

TEST(Refine, SlicedRunIsBitIdenticalToOneSlice) {
  const ahrs::test::TiltedBoard board;
  const auto d = board.manoeuvre(30, 2);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*d, n), core::Status::ok);
  core::RefineSettings rs;
  rs.dip_weight = 64.0f;
  rs.dip_ref = 0.9f;
  const core::Genes start{};
  const core::RefineResult whole = refine(*d, n, start, rs);
  const core::RefineResult sliced = refine(*d, n, start, rs, 100);
  EXPECT_TRUE(same_bits(whole, sliced));
  EXPECT_GT(whole.accepted, 0u);
  EXPECT_EQ(core::RefineRun::objective(whole.genes, *d, n, rs), whole.objective);
}

TEST(Refine, KeepsTheIterationBoundAndTheGeneMask) {
  const auto pd = ahrs::test::paper_data(4);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*pd.data, n), core::Status::ok);
  core::RefineSettings rs;
  rs.iterations = 2;
  rs.gene_mask = 0x03b;  // the yaw-only genes
  core::Genes start{};
  start.s[core::kK22] = 0.1f;  // not fitted: must come back as 0
  const core::RefineResult r = refine(*pd.data, n, start, rs);
  EXPECT_LE(r.iterations, 2u);
  EXPECT_EQ(r.genes.s[core::kDx2], 0.0f);
  EXPECT_EQ(r.genes.s[core::kK20], 0.0f);
  EXPECT_EQ(r.genes.s[core::kK21], 0.0f);
  EXPECT_EQ(r.genes.s[core::kK22], 0.0f);
  EXPECT_NE(r.genes.s[core::kDx0], 0.0f);
}

TEST(Refine, CancelStopsAndBadSettingsAreRefused) {
  const auto pd = ahrs::test::paper_data(4);
  core::Normalisation n{};
  ASSERT_EQ(core::normalise_sphere_fit(*pd.data, n), core::Status::ok);
  core::RefineRun run;
  core::RefineSettings bad;
  bad.iterations = 0;
  EXPECT_EQ(run.start(*pd.data, n, core::Genes{}, bad), core::Status::invalid_settings);
  bad = core::RefineSettings{};
  bad.gene_mask = 0;
  EXPECT_EQ(run.start(*pd.data, n, core::Genes{}, bad), core::Status::invalid_settings);
  ASSERT_EQ(run.start(*pd.data, n, core::Genes{}, core::RefineSettings{}), core::Status::ok);
  EXPECT_FALSE(run.step(64));
  run.cancel();
  EXPECT_FALSE(run.step(1u << 30));
  core::RefineResult r;
  EXPECT_EQ(run.finish(r), core::Status::not_running);
}
