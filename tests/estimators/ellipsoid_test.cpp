// The closed-form ellipsoid fit that starts Levenberg-Marquardt.
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/estimators/estimators.hpp"
#include "simulate.hpp"

namespace ahrs::test {
namespace {

TEST(Ellipsoid, RecoversTheLowerTriangularCorrectionExactly) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Scenario s;
    s.truth = random_truth(seed);
    s.seed = seed;
    const est::Fit fit = est::fit_ellipsoid(simulate(s));
    ASSERT_TRUE(fit.ok()) << fit.why();
    // Only the triangular factor with a positive diagonal matches the truth gene for gene.
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], s.truth[i], 1e-9) << "gene " << i;
  }
}

TEST(Ellipsoid, CloseToTheTruthOnThePapersData) {
  const est::Fit fit = est::fit_ellipsoid(paper_data(4096, 1));
  ASSERT_TRUE(fit.ok()) << fit.why();
  const Genes9 truth = paper_truth();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], truth[i], 0.01) << "gene " << i;
}

TEST(Ellipsoid, HyperboloidIsNotAnEllipsoid) {
  const est::Fit fit = est::fit_ellipsoid(hyperboloid(500, 1));
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.why().find("not an ellipsoid"), std::string::npos) << fit.why();
}

TEST(Ellipsoid, PlanarRingIsNotAnEllipsoid) {
  Scenario s;
  s.min_z = s.max_z = 0.0;  // one great circle: a plane pair or cylinder fits as well
  const est::Fit fit = est::fit_ellipsoid(simulate(s));
  EXPECT_FALSE(fit.ok());
}

}  // namespace
}  // namespace ahrs::test
