// Levenberg-Marquardt with the accelerometer term and with reduced models (gene masks), on the
// vehicle simulator's data (firmware/sim vehicle_sim.hpp) taken to normalised units by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "ahrs/core/fitness.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "ahrs/sim/vehicle_sim.hpp"

namespace ahrs::test {
namespace {

using est::Genes9;
using est::Vec3d;

// Samples in a unit field (scale 1, no distortion beyond the preset's) with their gravity.
struct Data {
  std::vector<Vec3d> mag, gravity;
  sim::VehicleSettings settings;
};

// scale: the field strength; bias_z: the vertical hard iron (the preset's 0.5 by default). The
// reduced-model tests choose them so that the data look normalised (|n| near 1), as after the
// core's sphere fit: a reduced model cannot rescale the vertical axis.
Data vehicle(double envelope, uint64_t seed, double noise_factor = 1.0, double scale = 1.0,
             double bias_z = 0.5) {
  Data d;
  d.settings = sim::vehicle_preset(envelope, seed);
  d.settings.distortion.scale = scale;
  for (double& b : d.settings.distortion.bias) b /= 50.0;
  d.settings.distortion.bias[2] = bias_z;
  d.settings.noise_sigma = 0.024 * noise_factor;
  d.settings.accel_sigma *= noise_factor;
  sim::VehicleSim gen;
  EXPECT_EQ(gen.start(d.settings), core::Status::ok);
  sim::VehicleSample s{};
  while (gen.next(s)) {
    d.mag.push_back({s.mag[0], s.mag[1], s.mag[2]});
    const double len = std::sqrt(s.acc[0] * s.acc[0] + s.acc[1] * s.acc[1] + s.acc[2] * s.acc[2]);
    d.gravity.push_back({s.acc[0] / len, s.acc[1] / len, s.acc[2] / len});
  }
  return d;
}

// The paper's distortion D = 1.2·X̂ + 0.5 corrected: K = I/6, ΔX = 5/12.
Genes9 truth() {
  const double k = 1.0 / 6.0, b = 5.0 / 12.0;
  return Genes9{b, b, b, k, 0, k, 0, 0, k};
}

double heading_rms_deg(const Data& d, const Genes9& g, double tilt_deg) {
  const double rad = std::numbers::pi / 180.0, t = tilt_deg * rad;
  double sq = 0;
  int n = 0;
  for (double pitch : {-t, 0.0, t})
    for (double roll : {-t, 0.0, t})
      for (int k = 0; k < 36; ++k) {
        const sim::Attitude a{k * 10.0 * rad, pitch, roll};
        double m[3], grav[3];
        sim::reading(d.settings, a, m, grav);
        const Vec3d x = est::correct(g, {m[0], m[1], m[2]});
        const double b[3] = {x[0], x[1], x[2]};
        const double e = sim::heading_error(a.heading, sim::heading_of(b, pitch, roll)) / rad;
        sq += e * e;
        ++n;
      }
  return std::sqrt(sq / n);
}

est::LmOptions with_accel(const Data& d, double weight) {
  est::LmOptions o;
  o.gravity = d.gravity;
  o.dip_weight = weight;
  return o;
}

TEST(LmAccel, RecoversTheTruthExactlyOnNoiseFreeLimitedRotation) {
  // ±30°: magnitude alone does not determine the calibration; with the dip it is exact.
  const Data d = vehicle(30, 1, 0.0);
  const est::Fit fit = est::fit_lm(d.mag, with_accel(d, 4.0));
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], truth()[i], 1e-7) << "gene " << i;
  EXPECT_LT(fit.extra.at("dip_spread").get<double>(), 1e-7);
  EXPECT_EQ(fit.extra.at("dip_count").get<std::size_t>(), d.mag.size());
  EXPECT_NEAR(std::abs(fit.extra.at("dip_mean").get<double>()), std::sin(70.0 * std::numbers::pi / 180),
              1e-6);
}

TEST(LmAccel, FixesTheHeadingWhereTheMagnitudeAloneCannot) {
  const Data d = vehicle(30, 2);
  const est::Fit magnitude = est::fit_lm(d.mag, {});
  const est::Fit dip = est::fit_lm(d.mag, with_accel(d, 64.0));
  ASSERT_TRUE(dip.ok()) << dip.why();
  EXPECT_LT(heading_rms_deg(d, dip.genes, 15), 1.0);
  // Magnitude only: either the fit refuses (degenerate) or its heading is far off.
  if (magnitude.ok()) EXPECT_GT(heading_rms_deg(d, magnitude.genes, 15), 3.0);
  else
    EXPECT_EQ(magnitude.why().rfind("degenerate solution", 0), 0u) << magnitude.why();
}

// F in double, written out plainly (two passes, so the spread has no cancellation).
double plain_f(const Data& d, std::size_t count, const Genes9& g, double weight, double* sse) {
  std::vector<double> c;
  double e2 = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3d x = est::correct(g, d.mag[i]);
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    e2 += (1 - len) * (1 - len);
    c.push_back((d.gravity[i][0] * x[0] + d.gravity[i][1] * x[1] + d.gravity[i][2] * x[2]) / len);
  }
  double mean = 0, spread = 0;
  for (double v : c) mean += v / static_cast<double>(c.size());
  for (double v : c) spread += (v - mean) * (v - mean);
  if (sse) *sse = e2;
  return e2 + weight * spread;
}

// The LM minimises the core's F (fitness.hpp): the total it reports is that F, and it is at a
// minimum there.
TEST(LmAccel, MinimisesTheSameFitnessAsTheCore) {
  const Data d = vehicle(45, 3);
  const double weight = 4.0;
  const est::Fit fit = est::fit_lm(d.mag, with_accel(d, weight));
  ASSERT_TRUE(fit.ok()) << fit.why();
  double sse = 0;
  const double total = plain_f(d, d.mag.size(), fit.genes, weight, &sse);
  EXPECT_NEAR(total, fit.extra.at("total").get<double>(), 1e-9 * total);
  EXPECT_NEAR(sse, fit.sse, 1e-9 * sse);
  for (int i = 0; i < 9; ++i)
    for (double step : {-1e-3, 1e-3}) {
      Genes9 moved = fit.genes;
      moved[i] += step;
      EXPECT_GT(plain_f(d, d.mag.size(), moved, weight, nullptr), total)
          << "gene " << i << " step " << step;
    }
}

// The core's float formula gives the same F, on a GA-subset-sized sample (256: over all 4096
// samples float's Σc² - (Σc)²/n cancels too much to compare).
TEST(LmAccel, CoreFloatFitnessAgreesOnASubset) {
  const Data d = vehicle(30, 8);
  const double weight = 4.0;
  const std::size_t n = 256;
  Data small = d;
  small.mag.resize(n);
  small.gravity.resize(n);
  const est::Fit fit = est::fit_lm(small.mag, with_accel(small, weight));
  ASSERT_TRUE(fit.ok()) << fit.why();
  std::vector<core::Vec3f> field, grav;
  for (std::size_t i = 0; i < n; ++i) {
    field.push_back({static_cast<float>(d.mag[i][0]), static_cast<float>(d.mag[i][1]),
                     static_cast<float>(d.mag[i][2])});
    grav.push_back({static_cast<float>(d.gravity[i][0]), static_cast<float>(d.gravity[i][1]),
                    static_cast<float>(d.gravity[i][2])});
  }
  core::Genes pop[1];
  for (int i = 0; i < 9; ++i) pop[0].s[i] = static_cast<float>(fit.genes[i]);
  core::Accum a{0, 0, 0};
  core::evaluate_population_scalar(pop, 1, field.data(), grav.data(), static_cast<uint32_t>(n),
                                   &a);
  // The sums the core accumulates, against the same sums in double: each sample's dip cosine
  // is the same. (The combined s2 - s1²/n cancels in float, so it is not compared itself.)
  double s1 = 0, s2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d x = est::correct(fit.genes, small.mag[i]);
    const double c = (small.gravity[i][0] * x[0] + small.gravity[i][1] * x[1] +
                      small.gravity[i][2] * x[2]) /
                     std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    s1 += c;
    s2 += c * c;
  }
  EXPECT_NEAR(a.s1, s1, 1e-5 * std::abs(s1));
  EXPECT_NEAR(a.s2, s2, 1e-5 * s2);
  const double ng = static_cast<double>(n);
  EXPECT_NEAR(fit.sse + weight * (s2 - s1 * s1 / ng), fit.extra.at("total").get<double>(),
              1e-9);
  EXPECT_NEAR(a.sse, fit.sse, 1e-4 * fit.sse);
}

TEST(LmMask, FixedGenesStayZeroAndHaveNoStandardError) {
  // Yaw-only, ±2° wobble; horizontal radius 2·1.2·cos 70° = 0.82, level z about 0.3.
  const Data d = vehicle(2, 4, 1.0, 2.0, 0.3 - 2.4 * std::sin(70.0 * std::numbers::pi / 180));
  est::LmOptions o;
  o.gene_mask = est::kYawGenes;
  const est::Fit fit = est::fit_lm(d.mag, o);
  ASSERT_TRUE(fit.ok()) << fit.why();
  for (int i : {2, 6, 7, 8}) {
    EXPECT_EQ(fit.genes[i], 0.0) << "gene " << i;
    EXPECT_TRUE(fit.extra.at("std_error")[static_cast<std::size_t>(i)].is_null());
  }
  for (int i : {0, 1, 3, 4, 5}) EXPECT_GT(fit.extra.at("std_error")[static_cast<std::size_t>(i)].get<double>(), 0.0);
  EXPECT_EQ(fit.extra.at("fitted"), (nlohmann::json{"dx0", "dx1", "k00", "k10", "k11"}));
  EXPECT_EQ(fit.extra.at("fixed"), (nlohmann::json{"dx2", "k20", "k21", "k22"}));
  // At level the heading needs only the horizontal genes: under 1°.
  EXPECT_LT(heading_rms_deg(d, fit.genes, 0), 1.0);
}

TEST(LmMask, ReducedModelRecoversTheHorizontalGenesWithoutNoise) {
  // Exactly level, noise-free: the horizontal circle is determined, the vertical is not.
  // Horizontal radius 0.8 (scale 0.8/(1.2 cos 70°)), centred on (0.5, 0.5); z set to 0 (the
  // vertical genes are 0 only if z is).
  const double r = 0.8, scale = r / (1.2 * std::cos(70.0 * std::numbers::pi / 180));
  Data d = vehicle(0, 5, 0.0, scale);
  for (Vec3d& m : d.mag) m[2] = 0.0;
  est::LmOptions o;
  o.gene_mask = est::kYawGenes;
  const est::Fit fit = est::fit_lm(d.mag, o);
  ASSERT_TRUE(fit.ok()) << fit.why();
  // The reduced correction maps the circle to the unit circle: a00 = a11 = 1/r, Δx = 0.5·a00.
  const double a = 1.0 / r;
  EXPECT_NEAR(fit.genes[3], 1.0 - a, 1e-7);
  EXPECT_NEAR(fit.genes[5], 1.0 - a, 1e-7);
  EXPECT_NEAR(fit.genes[4], 0.0, 1e-7);
  EXPECT_NEAR(fit.genes[0], 0.5 * a, 1e-7);
  EXPECT_NEAR(fit.genes[1], 0.5 * a, 1e-7);
  // The full model on the same plane is refused: nine genes are not determined.
  EXPECT_FALSE(est::fit_lm(d.mag, {}).ok());
}

TEST(LmOptionsCheck, BadMaskWeightOrGravityAreErrors) {
  const Data d = vehicle(30, 6);
  est::LmOptions o;
  o.gene_mask = 0;
  EXPECT_NE(est::fit_lm(d.mag, o).why().find("gene mask 0"), std::string::npos);
  o.gene_mask = 0x200;
  EXPECT_FALSE(est::fit_lm(d.mag, o).ok());
  o = with_accel(d, -1.0);
  EXPECT_NE(est::fit_lm(d.mag, o).why().find("accelerometer weight"), std::string::npos);
  o = with_accel(d, 4.0);
  o.gravity = std::span(d.gravity).first(10);
  EXPECT_EQ(est::fit_lm(d.mag, o).why(), "gravity has 10 entries for 4096 samples");
  std::vector<Vec3d> g = d.gravity;
  g[12][2] = NAN;
  o.gravity = g;
  EXPECT_EQ(est::fit_lm(d.mag, o).why(), "gravity of sample 12 axis 2 is not finite");
}

TEST(LmAccel, SamplesWithoutGravityAreLeftOutOfTheTerm) {
  Data d = vehicle(30, 7);
  for (std::size_t i = 0; i < d.gravity.size(); i += 3) d.gravity[i] = {0, 0, 0};
  const est::Fit fit = est::fit_lm(d.mag, with_accel(d, 4.0));
  ASSERT_TRUE(fit.ok()) << fit.why();
  EXPECT_EQ(fit.extra.at("dip_count").get<std::size_t>(), d.mag.size() - (d.mag.size() + 2) / 3);
}

// Noise-aware lm (LmOptions::noise_aware). At ±15° the plain minimum of F is biased by the
// magnetometer noise, mostly through the dip term's spread (bench/README, "The accelerometer term
// on a vehicle that cannot tumble"): the vertical and diagonal genes move together by several
// standard deviations, the same way on every seed.
est::LmOptions noise_aware(const Data& d, double sigma = 0.0) {
  est::LmOptions o = with_accel(d, 64.0);
  o.noise_aware = true;
  o.noise_sigma = sigma;
  return o;
}

TEST(LmNoiseAware, RemovesTheNoiseBiasOfTheVerticalGenes) {
  constexpr int kSeeds = 6;
  double plain_k22 = 0, aware_k22 = 0, plain_dx2 = 0, aware_dx2 = 0, plain_rms = 0,
         aware_rms = 0, weighted_k22 = 0, weighted_dx2 = 0, weighted_rms = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Data d = vehicle(15, static_cast<uint64_t>(seed));
    const est::Fit plain = est::fit_lm(d.mag, with_accel(d, 64.0));
    const est::Fit aware = est::fit_lm(d.mag, noise_aware(d));
    ASSERT_TRUE(plain.ok()) << plain.why();
    ASSERT_TRUE(aware.ok()) << aware.why();
    est::LmOptions wo = with_accel(d, 64.0);
    wo.noise_weighted = true;
    const est::Fit weighted = est::fit_lm(d.mag, wo);
    ASSERT_TRUE(weighted.ok()) << weighted.why();
    weighted_k22 += (weighted.genes[8] - truth()[8]) / kSeeds;
    weighted_dx2 += (weighted.genes[2] - truth()[2]) / kSeeds;
    weighted_rms += heading_rms_deg(d, weighted.genes, 15) / kSeeds;
    plain_k22 += (plain.genes[8] - truth()[8]) / kSeeds;
    aware_k22 += (aware.genes[8] - truth()[8]) / kSeeds;
    plain_dx2 += (plain.genes[2] - truth()[2]) / kSeeds;
    aware_dx2 += (aware.genes[2] - truth()[2]) / kSeeds;
    plain_rms += heading_rms_deg(d, plain.genes, 15) / kSeeds;
    aware_rms += heading_rms_deg(d, aware.genes, 15) / kSeeds;
  }
  std::printf("±15°, %d seeds: mean error k22 %+.4f plain, %+.4f noise-aware; Δx2 %+.4f, %+.4f; "
              "heading RMS %.3f°, %.3f°; noise-weighted (no σ) k22 %+.4f, Δx2 %+.4f, %.3f°\n",
              kSeeds, plain_k22, aware_k22, plain_dx2, aware_dx2, plain_rms, aware_rms,
              weighted_k22, weighted_dx2, weighted_rms);
  // Measured (printed above): k22 +0.057 plain, +0.001 noise-aware; Δx2 -0.097, -0.003; heading
  // 1.35°, 0.15°; noise-weighted +0.003, -0.005, 0.14°. The plain means are far outside the seeds' spread (bench/limited_rotation
  // --gene-stats: t = 53 for k22 over 40 seeds), the noise-aware ones near the truth.
  EXPECT_GT(plain_k22, 0.04);
  EXPECT_LT(plain_dx2, -0.05);
  EXPECT_LT(std::abs(aware_k22), 0.006);
  EXPECT_LT(std::abs(aware_dx2), 0.01);
  EXPECT_GT(plain_rms, 0.8);
  EXPECT_LT(aware_rms, 0.3);
  // The noise-weighted fit needs no σ and removes the same bias.
  EXPECT_LT(std::abs(weighted_k22), 0.006);
  EXPECT_LT(std::abs(weighted_dx2), 0.01);
  EXPECT_LT(weighted_rms, 0.3);
}

TEST(LmNoiseAware, BothNoiseModelsOrABadSigmaAreErrors) {
  const Data d = vehicle(30, 7);
  est::LmOptions o = noise_aware(d);
  o.noise_weighted = true;
  EXPECT_NE(est::fit_lm(d.mag, o).why().find("choose one"), std::string::npos);
  o = noise_aware(d, -0.1);
  EXPECT_NE(est::fit_lm(d.mag, o).why().find("noise_sigma"), std::string::npos);
}

TEST(LmNoiseAware, EstimatesTheNoiseFromTheResidual) {
  const Data d = vehicle(30, 5);
  const est::Fit fit = est::fit_lm(d.mag, noise_aware(d));
  ASSERT_TRUE(fit.ok()) << fit.why();
  EXPECT_EQ(fit.extra.at("noise_sigma_source"), "estimated");
  // The simulator's σ is 0.024 per axis in these units (scale 1).
  EXPECT_NEAR(fit.extra.at("noise_sigma").get<double>(), 0.024, 0.024 * 0.03);
  // total stays the uncorrected F, and the correction is about the noise's share of it.
  double sse = 0;
  EXPECT_NEAR(plain_f(d, d.mag.size(), fit.genes, 64.0, &sse),
              fit.extra.at("total").get<double>(), 1e-9 * fit.extra.at("total").get<double>());
  EXPECT_GT(fit.extra.at("noise_correction").get<double>(),
            0.8 * fit.extra.at("total").get<double>());
  // The noise-weighted fit reports the σ its residual implies (magcal prints it), unused.
  est::LmOptions wo = with_accel(d, 64.0);
  wo.noise_weighted = true;
  const est::Fit weighted = est::fit_lm(d.mag, wo);
  ASSERT_TRUE(weighted.ok()) << weighted.why();
  EXPECT_NE(weighted.extra.at("noise_sigma_source").get<std::string>().find("not used"),
            std::string::npos);
  EXPECT_NEAR(weighted.extra.at("noise_sigma").get<double>(), 0.024, 0.024 * 0.03);
}

TEST(LmNoiseAware, GivenSigmaIsUsedAndNoiseFreeDataStayExact) {
  const Data noisy = vehicle(30, 6);
  const est::Fit given = est::fit_lm(noisy.mag, noise_aware(noisy, 0.024));
  ASSERT_TRUE(given.ok()) << given.why();
  EXPECT_EQ(given.extra.at("noise_sigma_source"), "given");
  EXPECT_EQ(given.extra.at("noise_sigma").get<double>(), 0.024);
  // Without noise the estimated σ is (nearly) 0 and the truth is still found.
  const Data clean = vehicle(30, 1, 0.0);
  const est::Fit fit = est::fit_lm(clean.mag, noise_aware(clean));
  ASSERT_TRUE(fit.ok()) << fit.why();
  EXPECT_LT(fit.extra.at("noise_sigma").get<double>(), 1e-6);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(fit.genes[i], truth()[i], 1e-6) << "gene " << i;
  est::LmOptions wo = with_accel(clean, 64.0);
  wo.noise_weighted = true;
  const est::Fit weighted = est::fit_lm(clean.mag, wo);
  ASSERT_TRUE(weighted.ok()) << weighted.why();
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(weighted.genes[i], truth()[i], 1e-6) << "noise-weighted gene " << i;
}

}  // namespace
}  // namespace ahrs::test
