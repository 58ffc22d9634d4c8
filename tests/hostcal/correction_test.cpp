// Conversion of corrections between the GA's normalised units and input units, checked by a
// round trip through simulated data whose exact correction is known (truth.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/truth.hpp"
#include "ahrs/sim/mag_sim.hpp"

namespace {

using namespace ahrs::hostcal;
namespace core = ahrs::core;
namespace sim = ahrs::sim;

double norm3(const Vec3d& v) { return std::hypot(v[0], v[1], v[2]); }

// A distortion with every lower-triangular entry in use, in µT.
sim::SimSettings skewed(double scale, double noise, bool integer) {
  sim::SimSettings s = sim::preset_paper();
  const double K[3][3] = {{0.15, 0, 0}, {0.08, -0.1, 0}, {-0.05, 0.12, 0.25}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.distortion.K[i][j] = K[i][j];
  s.distortion.bias[0] = 0.6 * scale;
  s.distortion.bias[1] = -0.3 * scale;
  s.distortion.bias[2] = 0.9 * scale;
  s.distortion.scale = scale;
  s.noise_sigma = noise;
  s.seed = 7;
  s.integer = integer;
  return s;
}

Truth truth_of(const sim::SimSettings& s) {
  Mat3d K{};
  Vec3d b{};
  for (int i = 0; i < 3; ++i) {
    b[i] = s.distortion.bias[i];
    for (int j = 0; j < 3; ++j) K[i][j] = s.distortion.K[i][j];
  }
  return truth_from_distortion(K, b, s.distortion.scale);
}

Recording simulate(const sim::SimSettings& s) {
  sim::MagSim gen;
  EXPECT_EQ(gen.start(s), core::Status::ok);
  Recording r;
  r.source = "sim";
  double d[3];
  while (gen.next(d)) {
    r.mag.push_back({d[0], d[1], d[2]});
    r.line.push_back(static_cast<uint32_t>(r.mag.size() + 1));
  }
  return r;
}

TEST(HostcalCorrection, GenesAndCorrectionAreTheSameNumbers) {
  const GeneVector g{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  const Correction c = genes_to_correction(g);
  EXPECT_EQ(c.bias, (Vec3d{0.1, 0.2, 0.3}));
  EXPECT_EQ(c.K[0], (Vec3d{0.4, 0, 0}));
  EXPECT_EQ(c.K[1], (Vec3d{0.5, 0.6, 0}));
  EXPECT_EQ(c.K[2], (Vec3d{0.7, 0.8, 0.9}));
  EXPECT_EQ(correction_to_genes(c), g);
  // apply_correction() is the core's model, corrected = D - K·D - ΔX.
  core::Genes cg{};
  for (int j = 0; j < 9; ++j) cg.s[j] = static_cast<float>(g[j]);
  const core::Vec3f cf = core::correct(cg, core::Vec3f{0.5f, -1.0f, 2.0f});
  const Vec3d cd = apply_correction(c, {0.5, -1.0, 2.0});
  EXPECT_NEAR(cd[0], cf.x, 1e-6);
  EXPECT_NEAR(cd[1], cf.y, 1e-6);
  EXPECT_NEAR(cd[2], cf.z, 1e-6);
}

TEST(HostcalCorrection, TruthCorrectionMakesNoiseFreeSimulatedSamplesUnitLength) {
  for (double scale : {1.0, 48.0, 2000.0}) {
    const sim::SimSettings s = skewed(scale, 0.0, false);
    const Truth t = truth_of(s);
    for (const Vec3d& d : simulate(s).mag) {
      // Double rounding of values up to ~4000 (counts): 1e-11.
      ASSERT_NEAR(norm3(apply_correction(t.correction, d)), 1.0, 1e-11) << scale;
      const Vec3d dn{d[0] / scale, d[1] / scale, d[2] / scale};
      ASSERT_NEAR(norm3(apply_correction(t.correction_normalised, dn)), 1.0, 1e-12) << scale;
    }
  }
}

// Truth correction (input units) -> genes through the dataset's normalisation -> input units.
TEST(HostcalCorrection, RoundTripThroughTheNormalisation) {
  struct Case {
    double scale;
    bool integer;
  };
  for (const Case c : {Case{1.0, false}, Case{48.0, false}, Case{2000.0, true}}) {
    const sim::SimSettings s = skewed(c.scale, 0.0, c.integer);
    const Truth t = truth_of(s);
    const Recording r = simulate(s);
    auto data = std::make_unique<core::Dataset>();
    const DatasetInfo info = to_dataset(r, *data);
    EXPECT_EQ(info.mag_integer, c.integer);
    const core::Normalisation n = normalise(*data, info, std::nullopt, r);

    const GeneVector g = input_to_genes(t.correction, n, info.mag_unit);
    // The genes correct the dataset's normalised samples to unit length, up to quantisation
    // (half a count against the field: 1e-4 for 2000 counts, less for the quantised cases).
    const double tol = c.integer ? 1e-3 : 1e-4;
    for (const Vec3d& v : normalised_samples(*data, n))
      ASSERT_NEAR(norm3(apply_correction(genes_to_correction(g), v)), 1.0, tol) << c.scale;
    // And the core's float32 fitness of those genes is at that floor.
    core::Genes cg{};
    for (int j = 0; j < 9; ++j) cg.s[j] = static_cast<float>(g[j]);
    EXPECT_LT(core::dataset_fitness(cg, *data, n).rms, tol / 2) << c.scale;

    // Back to input units: the truth again, to double rounding.
    const Correction back = genes_to_input(g, n, info.mag_unit);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(back.bias[i], t.correction.bias[i], 1e-12 * (1 + std::fabs(t.correction.bias[i])));
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(back.K[i][j], t.correction.K[i][j], 1e-12) << c.scale << " " << i << j;
        if (j > i) {
          EXPECT_EQ(back.K[i][j], 0.0);
        }
      }
    }
  }
}

TEST(HostcalCorrection, InputUnitsReproduceTheGenesCorrectionOnRawSamples) {
  // |D - K_in·D - bias_in| equals |corrected| of the normalised sample, for arbitrary genes.
  const GeneVector g{0.05, -0.02, 0.1, 0.12, -0.03, 0.08, 0.02, 0.04, -0.1};
  core::Normalisation n{};
  n.centre[0] = 120.5f;
  n.centre[1] = -40.25f;
  n.centre[2] = 300.0f;
  n.scale = 1750.0f;
  const double unit = 0.0016;  // µT per count
  const Correction in = genes_to_input(g, n, unit);
  for (const Vec3d d : {Vec3d{3.0, -1.5, 2.2}, Vec3d{-2.5, 0.4, 3.9}, Vec3d{0.1, 2.9, -0.7}}) {
    const Vec3d a = apply_correction(in, d);
    const Vec3d b = apply_correction(genes_to_correction(g), normalise_input(d, n, unit));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a[j], b[j], 1e-12);
  }
  const GeneVector again = input_to_genes(in, n, unit);
  for (int j = 0; j < 9; ++j) EXPECT_NEAR(again[j], g[j], 1e-12);
}

TEST(HostcalCorrection, InverseOfLowerTriangular) {
  const Mat3d k{Vec3d{0.2, 0, 0}, Vec3d{0.1, -0.3, 0}, Vec3d{0.05, 0.4, 0.5}};
  const Mat3d inv = inverse_i_plus(k);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double p = 0.0;
      for (int m = 0; m < 3; ++m) p += ((i == m ? 1.0 : 0.0) + k[i][m]) * inv[m][j];
      EXPECT_NEAR(p, i == j ? 1.0 : 0.0, 1e-15);
    }
  EXPECT_EQ(inv[0][1], 0.0);
  EXPECT_EQ(inv[0][2], 0.0);
  EXPECT_EQ(inv[1][2], 0.0);
}

}  // namespace
