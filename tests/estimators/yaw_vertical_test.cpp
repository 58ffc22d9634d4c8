// fit_yaw_vertical: on noise-free level-ish data (full turns of heading, ±2° of pitch and roll)
// with the horizontal genes known, the dip at a known inclination gives back the vertical hard
// iron and the vertical axis's pick-up of the horizontal ones exactly; without it the corrected
// field's dip is wrong by tens of degrees. fit_yaw_joint: where the normalisation's centre is
// off the plane of the samples and the z axis picks up the horizontal field, the magnitude
// alone pulls the horizontal genes; fitted together with the vertical ones on the dip, all eight
// come back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ahrs/estimators/yaw_vertical.hpp"

namespace {

using ahrs::est::Genes9;
constexpr double kInclination = 66.0;
// Δx0 Δx1 Δx2 k00 k10 k11 k20 k21 k22, the correction X = A·n - Δx with A = I - K.
constexpr Genes9 kTruth{0.11, -0.07, 0.35, 0.05, 0.02, -0.04, 0.06, -0.03, 0.0};
using ahrs::est::Vec3d;

constexpr double kRad = 3.14159265358979323846 / 180.0;

// Body axes of a NED vector at heading h, pitch p, roll r (z-y-x).
Vec3d to_body(const Vec3d& v, double h, double p, double r) {
  const double ch = std::cos(h), sh = std::sin(h), cp = std::cos(p), sp = std::sin(p),
               cr = std::cos(r), sr = std::sin(r);
  const double x1 = ch * v[0] + sh * v[1], y1 = -sh * v[0] + ch * v[1], z1 = v[2];
  const double x2 = cp * x1 - sp * z1, z2 = sp * x1 + cp * z1;
  return {x2, cr * y1 + sr * z2, -sr * y1 + cr * z2};
}

// Two turns of heading with ±2° of pitch and roll, noise-free; z_offset shifts every sample's
// vertical reading (a normalisation centre off the plane of the samples, as the sphere fit of
// level data leaves it).
void yaw_samples(std::vector<Vec3d>& n, std::vector<Vec3d>& g, double z_offset);

TEST(YawVertical, RecoversTheVerticalGenesFromTheDip) {
  const double incl = 66.0;
  // The correction X = A·n - Δx with A = I - K lower-triangular; its inverse makes the readings.
  const Genes9 truth{0.11, -0.07, 0.35, 0.05, 0.02, -0.04, 0.06, -0.03, 0.0};
  const double a[3][3] = {{1 - truth[3], 0, 0},
                          {-truth[4], 1 - truth[5], 0},
                          {-truth[6], -truth[7], 1 - truth[8]}};
  std::vector<Vec3d> n, g;
  const Vec3d field{std::cos(incl * kRad), 0.0, std::sin(incl * kRad)};
  for (int i = 0; i < 720; ++i) {
    const double h = i * 0.5 * kRad, p = 2.0 * std::sin(i * 0.13) * kRad,
                 r = 2.0 * std::cos(i * 0.29) * kRad;
    const Vec3d x = to_body(field, h, p, r);
    const Vec3d grav = to_body({0.0, 0.0, 1.0}, h, p, r);
    // n = A⁻¹(x + Δx) by forward substitution.
    Vec3d y{x[0] + truth[0], x[1] + truth[1], x[2] + truth[2]}, v{};
    v[0] = y[0] / a[0][0];
    v[1] = (y[1] - a[1][0] * v[0]) / a[1][1];
    v[2] = (y[2] - a[2][0] * v[0] - a[2][1] * v[1]) / a[2][2];
    n.push_back(v);
    g.push_back(grav);
  }
  Genes9 horizontal = truth;
  horizontal[2] = horizontal[6] = horizontal[7] = 0.0;
  const auto f = ahrs::est::fit_yaw_vertical(n, g, horizontal, incl);
  ASSERT_EQ(f.why(), "");
  EXPECT_EQ(f.samples, 720);
  EXPECT_NEAR(f.genes[2], truth[2], 1e-6);
  EXPECT_NEAR(f.genes[6], truth[6], 1e-6);
  EXPECT_NEAR(f.genes[7], truth[7], 1e-6);
  EXPECT_LT(f.dip_rms_deg, 1e-6);
  for (int j : {0, 1, 3, 4, 5, 8}) EXPECT_EQ(f.genes[j], horizontal[j]);

  // Without the vertical genes the dip is far off: the fit had something to find.
  const Vec3d x0 = ahrs::est::correct(horizontal, n[0]);
  const double dip0 = std::asin((x0[0] * g[0][0] + x0[1] * g[0][1] + x0[2] * g[0][2]) /
                                std::sqrt(x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2])) / kRad;
  EXPECT_GT(std::fabs(dip0 - incl), 2.0);

  // From a horizontal correction 0.6 of the truth (as a sphere fit of level data gives) a full
  // Gauss-Newton step overshoots; the step halving still reaches the dip at the inclination.
  Genes9 shortened = horizontal;
  const double q = 0.6;
  shortened[0] *= q;
  shortened[1] *= q;
  shortened[3] = 1.0 - q * (1.0 - shortened[3]);
  shortened[5] = 1.0 - q * (1.0 - shortened[5]);
  shortened[4] *= q;
  const auto s = ahrs::est::fit_yaw_vertical(n, g, shortened, incl);
  ASSERT_EQ(s.why(), "");
  EXPECT_LT(s.dip_rms_deg, 0.2);

  // Bad input is refused with a sentence.
  EXPECT_NE(ahrs::est::fit_yaw_vertical(n, {}, horizontal, incl).why(), "");
  EXPECT_NE(ahrs::est::fit_yaw_vertical(n, g, horizontal, 90.0).why(), "");
}

}  // namespace

namespace {

void yaw_samples(std::vector<Vec3d>& n, std::vector<Vec3d>& g, double z_offset) {
  const Genes9& t = kTruth;
  const double a[3][3] = {{1 - t[3], 0, 0}, {-t[4], 1 - t[5], 0}, {-t[6], -t[7], 1 - t[8]}};
  const Vec3d field{std::cos(kInclination * kRad), 0.0, std::sin(kInclination * kRad)};
  for (int i = 0; i < 720; ++i) {
    const double h = i * 1.0 * kRad, p = 2.0 * std::sin(i * 0.13) * kRad,
                 r = 2.0 * std::cos(i * 0.29) * kRad;
    const Vec3d x = to_body(field, h, p, r);
    const Vec3d y{x[0] + t[0], x[1] + t[1], x[2] + t[2]};
    Vec3d v{};
    v[0] = y[0] / a[0][0];
    v[1] = (y[1] - a[1][0] * v[0]) / a[1][1];
    v[2] = (y[2] - a[2][0] * v[0] - a[2][1] * v[1]) / a[2][2] + z_offset;
    n.push_back(v);
    g.push_back(to_body({0.0, 0.0, 1.0}, h, p, r));
  }
}

}  // namespace

TEST(YawJoint, FittedTogetherTheHorizontalGenesAreNotPulledByTheVerticalReading) {
  std::vector<Vec3d> n, g;
  yaw_samples(n, g, -0.6);
  Genes9 truth = kTruth;
  truth[2] -= 0.6;  // the offset is the vertical hard iron's in these units
  ahrs::est::LmOptions o;
  o.gene_mask = ahrs::est::kYawGenes;
  const ahrs::est::Fit level = ahrs::est::fit_lm(n, o);
  ASSERT_TRUE(level.ok()) << level.why();
  const auto apart = ahrs::est::fit_yaw_vertical(n, g, level.genes, kInclination);
  ASSERT_EQ(apart.why(), "");
  const auto together = ahrs::est::fit_yaw_joint(n, g, apart.genes, kInclination);
  ASSERT_EQ(together.why(), "");
  double apart_worst = 0.0;
  for (int j = 0; j < 8; ++j) {
    EXPECT_NEAR(together.genes[j], truth[j], 1e-6) << "gene " << j;
    apart_worst = std::max(apart_worst, std::fabs(apart.genes[j] - truth[j]));
  }
  EXPECT_EQ(together.genes[8], 0.0);
  EXPECT_LT(together.dip_rms_deg, 1e-5);
  EXPECT_GT(apart_worst, 1e-3);  // fitted one after the other they were pulled
  EXPECT_NE(ahrs::est::fit_yaw_joint(n, {}, apart.genes, kInclination).why(), "");
  EXPECT_NE(ahrs::est::fit_yaw_joint(n, g, apart.genes, 89.5).why(), "");
  EXPECT_NE(ahrs::est::fit_yaw_joint(n, g, apart.genes, kInclination, 0.0).why(), "");
}
