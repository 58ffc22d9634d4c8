// The mirror and degeneracy guards, on constructed solutions and through fit_lm.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/estimators/estimators.hpp"
#include "simulate.hpp"

namespace ahrs::test {
namespace {

std::vector<Vec3d> sphere() { return simulate(Scenario{}); }

TEST(Guards, AcceptsTheIdentity) { EXPECT_EQ(est::check_genes(Genes9{}, sphere()), ""); }

TEST(Guards, MirrorWhenADiagonalOfIMinusKIsNotPositive) {
  Genes9 g{};
  g[5] = 2.0;  // 1 - k11 = -1
  EXPECT_EQ(est::check_genes(g, sphere()),
            "mirror solution: 1 - k11 = -1 is not positive (the field would be reversed)");
  g[5] = 1.0;  // exactly zero is reversed too (or lost)
  EXPECT_NE(est::check_genes(g, sphere()).find("mirror solution: 1 - k11 = 0"), std::string::npos);
}

TEST(Guards, DegenerateWhenIMinusKIsNearlySingular) {
  Genes9 g{};
  g[8] = 0.97;
  EXPECT_EQ(est::check_genes(g, sphere()),
            "degenerate solution: 1 - k22 = 0.03 makes I - K nearly singular");
}

TEST(Guards, DegenerateWhenEverySampleIsCorrectedTowardsOnePoint) {
  // Shrink the field to a tenth and move it one unit away: every corrected sample points nearly
  // the same way, and |corrected| ≈ 1 (a tiny F), the collapse the fitness alone would reward.
  Genes9 g{-1.0, 0, 0, 0.9, 0, 0.9, 0, 0, 0.9};
  EXPECT_EQ(est::check_genes(g, sphere()),
            "degenerate solution: the corrected samples collapse towards one direction");
}

TEST(Guards, NotFinite) {
  Genes9 g{};
  g[0] = NAN;
  EXPECT_EQ(est::check_genes(g, sphere()), "the solution is not finite");
}

// fit_lm from a mirrored start (row 0 of A and Δx0 negated: the same F) converges to the mirror
// optimum, and the guard rejects it.
TEST(Guards, LmRejectsAMirrorOptimum) {
  Scenario s;
  s.truth = random_truth(2);
  Genes9 start = s.truth;
  start[3] = 2.0 - s.truth[3];  // 1 - k00 -> -(1 - k00)
  start[0] = -s.truth[0];
  est::LmOptions o;
  o.start = start;
  const est::Fit fit = est::fit_lm(simulate(s), o);
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.why().rfind("mirror solution: 1 - k00 = ", 0), 0u) << fit.why();
}

// Started near the collapse, LM follows F down to I - K ≈ 0 and the guard rejects it.
TEST(Guards, LmRejectsACollapsedOptimum) {
  Scenario s;
  s.truth = random_truth(2);
  est::LmOptions o;
  o.start = Genes9{-1.0, 0, 0, 0.99, 0, 0.99, 0, 0, 0.99};
  const est::Fit fit = est::fit_lm(simulate(s), o);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.why().find("degenerate solution"), std::string::npos) << fit.why();
}

// A single great circle leaves directions of the nine parameters in which F does not change.
TEST(Guards, LmRejectsPlanarData) {
  Scenario s;
  s.truth = random_truth(5);
  s.min_z = s.max_z = 0.0;
  const est::Fit fit = est::fit_lm(simulate(s), {});
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.why().find("degenerate"), std::string::npos) << fit.why();
  for (double v : fit.genes) EXPECT_TRUE(std::isfinite(v));
}

TEST(Guards, RlsRejectsPlanarData) {
  Scenario s;
  s.truth = random_truth(5);
  s.min_z = s.max_z = 0.0;
  const est::Fit fit = est::fit_rls(simulate(s), {});
  ASSERT_FALSE(fit.ok());
  for (double v : fit.genes) EXPECT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace ahrs::test
