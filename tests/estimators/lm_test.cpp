// Levenberg-Marquardt: exact recovery of all nine parameters without noise, the statistical
// precision it claims (std_error) on the paper's data, and partial coverage.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ahrs/estimators/estimators.hpp"
#include "simulate.hpp"

namespace ahrs::test {
namespace {

Genes9 std_error(const est::Fit& f) { return f.extra.at("std_error").get<Genes9>(); }

TEST(Lm, RecoversAllNineParametersOnNoiseFreeData) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Scenario s;
    s.truth = random_truth(seed);
    s.seed = seed;
    const auto data = simulate(s);
    const est::Fit fit = est::fit_lm(data, {});
    ASSERT_TRUE(fit.ok()) << fit.why();
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
    EXPECT_LT(fit.rms, 1e-9);
    EXPECT_EQ(fit.extra.at("start"), "ellipsoid fit");
    EXPECT_TRUE(fit.extra.contains("termination"));
  }
}

TEST(Lm, RecoversTheIdentityFromAFarStart) {
  Scenario s;  // truth: no distortion at all
  const auto data = simulate(s);
  est::LmOptions o;
  o.start = Genes9{0.3, -0.2, 0.1, 0.2, 0.05, -0.2, -0.05, 0.05, 0.1};
  const est::Fit fit = est::fit_lm(data, o);
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], 0.0, 1e-9) << "gene " << i;
  EXPECT_EQ(fit.extra.at("start"), "given");
}

// On the paper's simulated data (σ = 0.024) every parameter lies within four of its own standard
// errors of the truth, and those standard errors are small enough for the Table 2 target.
TEST(Lm, PaperDataWithinItsStatisticalPrecision) {
  const Genes9 truth = paper_truth();
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const est::Fit fit = est::fit_lm(paper_data(4096, seed), {});
    ASSERT_TRUE(fit.ok()) << fit.why();
    const Genes9 se = std_error(fit);
    for (int i = 0; i < 9; ++i) {
      EXPECT_GT(se[i], 0.0);
      EXPECT_LT(se[i], 0.002) << "gene " << i;
      EXPECT_LT(std::abs(fit.genes[i] - truth[i]), 4.0 * se[i]) << "gene " << i << " seed " << seed;
    }
    // What is left is the measurement noise scaled by A = I - K = I/1.2: its radial part,
    // Gaussian with σ/1.2, has mean |·| of σ/1.2·√(2/π) ≈ 0.016.
    EXPECT_NEAR(fit.mean_abs, 0.024 / 1.2 * std::sqrt(2.0 / std::numbers::pi), 0.001);
  }
}

// The reported standard errors are honest: over independent noise draws, the spread of the
// estimates matches them (ratio of RMS error to mean standard error near 1).
TEST(Lm, StandardErrorsMatchTheSpreadOverSeeds) {
  const Genes9 truth = paper_truth();
  double sq[9] = {}, se_sum[9] = {};
  const int seeds = 12;
  for (int seed = 1; seed <= seeds; ++seed) {
    const est::Fit fit = est::fit_lm(paper_data(2048, 100 + seed), {});
    ASSERT_TRUE(fit.ok()) << fit.why();
    const Genes9 se = std_error(fit);
    for (int i = 0; i < 9; ++i) {
      sq[i] += (fit.genes[i] - truth[i]) * (fit.genes[i] - truth[i]);
      se_sum[i] += se[i];
    }
  }
  double ratio_sum = 0;
  for (int i = 0; i < 9; ++i) ratio_sum += std::sqrt(sq[i] / seeds) / (se_sum[i] / seeds);
  // Averaged over the nine genes: 108 squared errors, so the ratio is known to about ±10%.
  EXPECT_NEAR(ratio_sum / 9.0, 1.0, 0.3);
}

TEST(Lm, HemisphereNoiseFreeIsExact) {
  Scenario s;
  s.truth = random_truth(7);
  s.min_z = 0.0;
  const est::Fit fit = est::fit_lm(simulate(s), {});
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
}

// With noise, half a sphere still determines every parameter, less precisely than the full
// sphere, and the standard errors say so.
TEST(Lm, HemisphereWithNoiseIsWithinItsLargerStandardErrors) {
  Scenario s;
  s.truth = random_truth(5);
  s.noise = 0.01;
  const est::Fit full = est::fit_lm(simulate(s), {});
  s.min_z = 0.0;
  const est::Fit half = est::fit_lm(simulate(s), {});
  ASSERT_TRUE(full.ok()) << full.why();
  ASSERT_TRUE(half.ok()) << half.why();
  const Genes9 se_full = std_error(full), se_half = std_error(half);
  EXPECT_GT(se_half[2], 2.0 * se_full[2]);  // Δx2: the axis along which coverage is missing
  for (int i = 0; i < 9; ++i)
    EXPECT_LT(std::abs(half.genes[i] - s.truth[i]), 4.0 * se_half[i]) << "gene " << i;
}

// A narrow cap with noise does not determine the ellipsoid: the fit must say so rather than
// return a solution (the unconstrained optimum collapses I - K towards zero).
TEST(Lm, NarrowCapWithNoiseIsAnErrorNotAnAnswer) {
  Scenario s;
  s.truth = random_truth(5);
  s.noise = 0.01;
  s.min_z = 0.8;
  const est::Fit fit = est::fit_lm(simulate(s), {});
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.error->fault(), ahrs::Fault::failed);
  EXPECT_EQ(fit.why().rfind("degenerate solution: ", 0), 0u) << fit.why();
  for (double g : fit.genes) EXPECT_TRUE(std::isfinite(g));
}

TEST(Lm, NonConvergenceIsReported) {
  Scenario s;
  s.truth = random_truth(2);
  s.noise = 0.01;
  est::LmOptions o;
  o.max_iterations = 1;
  const est::Fit fit = est::fit_lm(simulate(s), o);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.why().find("did not converge in 1 iterations"), std::string::npos) << fit.why();
}

TEST(Lm, RejectsBadInputNamingTheSample) {
  Scenario s;
  auto data = simulate(s);
  data[17][1] = NAN;
  est::Fit fit = est::fit_lm(data, {});
  EXPECT_EQ(fit.why(), "sample 17 axis 1 is not finite");
  fit = est::fit_lm(std::span(data).first(8), {});
  EXPECT_EQ(fit.why(), "too few samples: 8 given, at least 9 needed");
  est::LmOptions o;
  o.max_iterations = 0;
  EXPECT_FALSE(est::fit_lm(simulate(s), o).ok());
}

}  // namespace
}  // namespace ahrs::test
