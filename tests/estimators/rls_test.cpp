// The paper's RLS on its 6-coefficient linearised model and the conversion back to genes.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/estimators/estimators.hpp"
#include "simulate.hpp"

namespace ahrs::test {
namespace {

Genes9 diagonal_truth(uint64_t seed) {
  Genes9 g = random_truth(seed);
  g[4] = g[6] = g[7] = 0.0;
  return g;
}

TEST(Rls, RecoversBiasAndGainsOnDiagonalDistortion) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Scenario s;
    s.truth = diagonal_truth(seed);
    s.seed = seed;
    // A vague prior (P0 = 1e8·I) leaves the recursive estimate at the batch least-squares one.
    const est::Fit fit = est::fit_rls(simulate(s), {1e8, 1.0});
    ASSERT_TRUE(fit.ok()) << fit.why();
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
    EXPECT_EQ(fit.iterations, 2000);
  }
}

TEST(Rls, DefaultPriorOnlyPullsSlightlyTowardsTheIdentity) {
  Scenario s;
  s.truth = diagonal_truth(3);
  const est::Fit fit = est::fit_rls(simulate(s), {});
  ASSERT_TRUE(fit.ok()) << fit.why();
  // P0 = 1e3: the prior weighs like 1e-3 of one sample against 2000 samples.
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-4) << "gene " << i;
}

TEST(Rls, ForgettingFactorStillConvergesOnConsistentData) {
  Scenario s;
  s.truth = diagonal_truth(4);
  const est::Fit fit = est::fit_rls(simulate(s), {1e3, 0.99});
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
  EXPECT_EQ(fit.extra.at("forgetting"), 0.99);
}

TEST(Rls, SaysMisalignmentIsNotEstimated) {
  Scenario s;
  s.truth = random_truth(1);  // with misalignment, which the model cannot represent
  const est::Fit fit = est::fit_rls(simulate(s), {});
  ASSERT_TRUE(fit.ok()) << fit.why();
  EXPECT_EQ(fit.genes[4], 0.0);
  EXPECT_EQ(fit.genes[6], 0.0);
  EXPECT_EQ(fit.genes[7], 0.0);
  EXPECT_EQ(fit.extra.at("misalignment"), "not estimated (6-coefficient model)");
  EXPECT_EQ(fit.extra.at("coefficients").size(), 6u);
}

// The paper's Table 2 case: RLS on the diagonal-only distortion with σ = 0.024 noise. The
// linearised model is fitted by algebraic least squares, whose regressors (x0², x1²) and
// left-hand side (-x2²) carry the noise too: that biases the estimate by O(σ²) (measured over 40
// seeds: +0.0023 on Δx2, -0.0045 on k22, four times less at σ/2), on top of a statistical spread
// of about 0.001. Bias within 0.005 and gains within 0.01 cover both with margin; lm, which has
// no such bias, is held to its own standard errors.
TEST(Rls, PaperDataBiasWithinAFewThousandths) {
  const Genes9 truth = paper_truth();
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const est::Fit fit = est::fit_rls(paper_data(4096, seed), {});
    ASSERT_TRUE(fit.ok()) << fit.why();
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(fit.genes[i] - truth[i]), 0.005) << i;
    for (int i : {3, 5, 8}) EXPECT_LT(std::abs(fit.genes[i] - truth[i]), 0.01) << i;
  }
}

TEST(Rls, HemisphereNoiseFreeIsExact) {
  Scenario s;
  s.truth = diagonal_truth(6);
  s.min_z = 0.0;
  const est::Fit fit = est::fit_rls(simulate(s), {1e8, 1.0});
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
}

TEST(Rls, ConversionInvertsTheCoefficientDefinitions) {
  // The paper's definitions evaluated forwards for known genes, then converted back.
  const double d0 = 0.8, d1 = 1.1, d2 = 0.9, b0 = 0.3, b1 = -0.2, b2 = 0.1;
  const std::array<double, 6> a{b0 * d0 / (d2 * d2), d0 * d0 / (d2 * d2), b1 * d1 / (d2 * d2),
                                d1 * d1 / (d2 * d2), b2 / d2,
                                (b0 * b0 + b1 * b1 + b2 * b2 - 1.0) / (d2 * d2)};
  Genes9 g{};
  ASSERT_EQ(est::rls_coefficients_to_genes(a, g), "");
  const Genes9 want{b0, b1, b2, 1 - d0, 0, 1 - d1, 0, 0, 1 - d2};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(g[i], want[i], 1e-14) << "gene " << i;
}

std::string convert(std::array<double, 6> a, Genes9& g) {
  g.fill(-7.0);  // marks untouched genes
  return est::rls_coefficients_to_genes(a, g);
}

TEST(Rls, ConversionReportsDivisionByZeroAndNegativeRoots) {
  Genes9 g{};
  EXPECT_EQ(convert({0, 0.0, 0, 1, 0, -1}, g), "division by zero: a1 = (1-k00)²/(1-k22)² = 0");
  EXPECT_EQ(convert({0, -0.5, 0, 1, 0, -1}, g),
            "root of a negative number: a1 = (1-k00)²/(1-k22)² = -0.5");
  EXPECT_EQ(convert({0, 1, 0, 0.0, 0, -1}, g), "division by zero: a3 = (1-k11)²/(1-k22)² = 0");
  EXPECT_EQ(convert({0, 1, 0, -2, 0, -1}, g),
            "root of a negative number: a3 = (1-k11)²/(1-k22)² = -2");
  // Q = a0²/a1 + a2²/a3 + a4² - a5: zero, then negative (an imaginary ellipsoid).
  EXPECT_EQ(convert({0, 1, 0, 1, 0, 0.0}, g),
            "division by zero: 1/(1-k22)² = a0²/a1 + a2²/a3 + a4² - a5 = 0");
  EXPECT_EQ(convert({0, 1, 0, 1, 0, 0.5}, g),
            "root of a negative number: 1/(1-k22)² = a0²/a1 + a2²/a3 + a4² - a5 = -0.5");
  EXPECT_EQ(convert({0, 1, NAN, 1, 0, -1}, g), "coefficient a2 is not finite");
  for (double v : g) EXPECT_EQ(v, -7.0);  // nothing partial written
}

TEST(Rls, HyperboloidDataIsAConversionErrorNotNaN) {
  const est::Fit fit = est::fit_rls(hyperboloid(500, 3), {});
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.why().find("cannot convert the linearised coefficients: root of a negative "
                           "number: a1"),
            std::string::npos)
      << fit.why();
  for (double v : fit.genes) EXPECT_TRUE(std::isfinite(v));
}

TEST(Rls, RejectsBadOptionsAndSamples) {
  Scenario s;
  auto data = simulate(s);
  EXPECT_EQ(est::fit_rls(data, {0.0, 1.0}).why(),
            "the initial covariance must be positive and finite, not 0");
  EXPECT_EQ(est::fit_rls(data, {1e3, 0.0}).why(), "the forgetting factor must be in (0, 1], not 0");
  EXPECT_EQ(est::fit_rls(data, {1e3, 1.5}).why(),
            "the forgetting factor must be in (0, 1], not 1.5");
  data[3][2] = INFINITY;
  EXPECT_EQ(est::fit_rls(data, {}).why(), "sample 3 axis 2 is not finite");
  EXPECT_EQ(est::fit_rls(std::span(data).first(5), {}).why(),
            "too few samples: 5 given, at least 6 needed");
  // What the caller gave cannot be used: an input fault, not a failed fit.
  EXPECT_EQ(est::fit_rls(data, {0.0, 1.0}).error->fault(), ahrs::Fault::input);
  EXPECT_EQ(est::fit_rls(data, {}).error->fault(), ahrs::Fault::input);
}

}  // namespace
}  // namespace ahrs::test
