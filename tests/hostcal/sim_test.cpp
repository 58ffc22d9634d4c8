// The paper's generator (firmware/sim): settings, determinism, the distribution of section 5.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ahrs/sim/mag_sim.hpp"

namespace {

namespace sim = ahrs::sim;
using ahrs::core::Status;

std::vector<std::array<double, 3>> run(const sim::SimSettings& s) {
  sim::MagSim gen;
  EXPECT_EQ(gen.start(s), Status::ok);
  std::vector<std::array<double, 3>> out;
  double d[3];
  while (gen.next(d)) out.push_back({d[0], d[1], d[2]});
  EXPECT_EQ(gen.produced(), s.samples);
  EXPECT_FALSE(gen.next(d));
  return out;
}

sim::SimSettings undistorted(double sigma) {
  sim::SimSettings s = sim::preset_paper();
  for (int i = 0; i < 3; ++i) {
    s.distortion.K[i][i] = 0.0;
    s.distortion.bias[i] = 0.0;
  }
  s.noise_sigma = sigma;
  return s;
}

TEST(MagSim, PaperPreset) {
  const sim::SimSettings s = sim::preset_paper();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.distortion.bias[i], 0.5);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(s.distortion.K[i][j], i == j ? 0.2 : 0.0);
  }
  EXPECT_EQ(s.distortion.scale, 1.0);
  EXPECT_EQ(s.noise_sigma, 0.024);
  EXPECT_EQ(s.samples, 4096u);
  EXPECT_FALSE(s.integer);
  EXPECT_EQ(sim::validate(s), Status::ok);
}

TEST(MagSim, SameSeedSameSamplesOtherSeedOthers) {
  sim::SimSettings s = sim::preset_paper();
  const auto a = run(s), b = run(s);
  EXPECT_EQ(a, b);
  s.seed = 2;
  const auto c = run(s);
  int same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += a[k] == c[k];
  EXPECT_EQ(same, 0);
}

TEST(MagSim, DirectionsFollowThePapersAngles) {
  // Without distortion and noise every sample is X̂ = (cos u cos v, sin u, cos u sin v).
  sim::SimSettings s = undistorted(0.0);
  s.samples = 20000;
  const auto d = run(s);
  int polar = 0, octant[8] = {};
  double mean_y = 0.0;
  for (const auto& x : d) {
    ASSERT_NEAR(std::hypot(x[0], x[1], x[2]), 1.0, 1e-12);
    ASSERT_LT(std::fabs(x[1]), 1.0);
    // u uniform in (-π/2, π/2): |y| = |sin u| > sin(π/4) exactly when |u| > π/4, half the time.
    polar += std::fabs(x[1]) > std::sqrt(0.5);
    mean_y += x[1] / static_cast<double>(d.size());
    ++octant[(x[0] > 0) + 2 * (x[1] > 0) + 4 * (x[2] > 0)];
  }
  // Binomial standard deviation for 20000 draws at p = 1/2 is 0.0035; 4 sigma.
  EXPECT_NEAR(polar / 20000.0, 0.5, 0.014);
  EXPECT_NEAR(mean_y, 0.0, 0.02);
  // v uniform in (-π, π) and u symmetric: every octant equally likely (1/8, sd 0.0023).
  for (int o : octant) EXPECT_NEAR(o / 20000.0, 0.125, 0.01);
}

TEST(MagSim, NoiseIsGaussianWithTheGivenSigma) {
  sim::SimSettings clean = undistorted(0.0), noisy = undistorted(0.024);
  clean.samples = noisy.samples = 20000;
  const auto a = run(clean), b = run(noisy);  // the same directions: noise is always drawn
  double sum = 0, sq = 0, quart = 0;
  int within = 0;
  const double n = 3.0 * 20000;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (int j = 0; j < 3; ++j) {
      const double e = (b[k][j] - a[k][j]) / 0.024;
      sum += e;
      sq += e * e;
      quart += e * e * e * e;
      within += std::fabs(e) < 1.0;
    }
  EXPECT_NEAR(sum / n, 0.0, 0.02);             // sd of the mean 0.004
  EXPECT_NEAR(sq / n, 1.0, 0.025);             // sd of the variance 0.006
  EXPECT_NEAR(quart / n, 3.0, 0.15);           // normal kurtosis; sd about 0.04
  EXPECT_NEAR(within / n, 0.6827, 0.01);       // sd 0.002
}

TEST(MagSim, DistortionScaleBiasAndIntegerCounts) {
  sim::SimSettings clean = undistorted(0.0);
  sim::SimSettings s = clean;
  const double K[3][3] = {{0.1, 0, 0}, {0.05, -0.2, 0}, {0.02, 0.03, 0.3}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.distortion.K[i][j] = K[i][j];
  s.distortion.bias[0] = 500;
  s.distortion.bias[1] = -250;
  s.distortion.bias[2] = 100;
  s.distortion.scale = 2000;
  s.noise_sigma = 10;
  s.integer = true;
  const auto x = run(clean), d = run(s);
  for (std::size_t k = 0; k < d.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(d[k][i], std::round(d[k][i]));
      double row = x[k][i];
      for (int j = 0; j <= i; ++j) row += K[i][j] * x[k][j];
      // Noise of σ = 10 counts plus rounding: 6σ never happens in 4096·3 draws.
      ASSERT_NEAR(d[k][i], 2000 * row + s.distortion.bias[i], 60.5);
    }
}

TEST(MagSim, RejectsInvalidSettings) {
  auto bad = [](auto change) {
    sim::SimSettings s = sim::preset_paper();
    change(s);
    sim::MagSim gen;
    double d[3];
    const bool refused = gen.start(s) == Status::invalid_settings && !gen.next(d);
    return refused && sim::validate(s) == Status::invalid_settings;
  };
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.distortion.K[0][1] = 0.1; }));  // upper triangle
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.distortion.K[1][1] = -1.0; }));  // axis flattened
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.distortion.K[2][0] = NAN; }));
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.distortion.bias[0] = INFINITY; }));
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.distortion.scale = 0.0; }));
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.noise_sigma = -0.1; }));
  EXPECT_TRUE(bad([](sim::SimSettings& s) { s.samples = 0; }));
  EXPECT_FALSE(bad([](sim::SimSettings& s) { s.distortion.K[1][0] = 0.7; }));  // lower: fine
}

}  // namespace
