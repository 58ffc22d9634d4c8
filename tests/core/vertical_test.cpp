// core::fit_vertical, the board's float32 fit of the vertical axis of a vehicle that can only
// yaw: on level-ish int16 data (full turns of heading, ±2° of pitch and roll) with the horizontal
// genes known, the dip at a known inclination gives back Δx2, k20, k21 (stage 1), and the joint
// stage all eight genes from a horizontal start that is off; both agree with the host's
// double-precision twins (est::fit_yaw_vertical, est::fit_yaw_joint) on noisy data; sliced as the
// board runs it, it gives the one-call result bit for bit; settings it cannot use are refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>
#include <vector>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/estimators/yaw_vertical.hpp"
#include "paper_data.hpp"

namespace core = ahrs::core;
namespace est = ahrs::est;

namespace {

constexpr double kRad = 3.14159265358979323846 / 180.0;
constexpr double kInclination = 66.0;
constexpr float kAccScale = 1.0f / 8192.0f;
// The normalisation the data are made with, so that the true genes are known in its units.
constexpr core::Normalisation kNorm{{120.0f, -80.0f, 300.0f}, 1500.0f};
// Δx0 Δx1 Δx2 k00 k10 k11 k20 k21 k22 (k22 = 0: level data cannot tell it from Δx2).
constexpr double kTruth[9] = {0.11, -0.07, 0.35, 0.05, 0.02, -0.04, 0.06, -0.03, 0.0};

// Body axes of a NED vector at heading h, pitch p, roll r (z-y-x).
void to_body(const double v[3], double h, double p, double r, double out[3]) {
  const double ch = std::cos(h), sh = std::sin(h), cp = std::cos(p), sp = std::sin(p),
               cr = std::cos(r), sr = std::sin(r);
  const double x1 = ch * v[0] + sh * v[1], y1 = -sh * v[0] + ch * v[1], z1 = v[2];
  const double x2 = cp * x1 - sp * z1, z2 = sp * x1 + cp * z1;
  out[0] = x2;
  out[1] = cr * y1 + sr * z2;
  out[2] = -sr * y1 + cr * z2;
}

// Two turns of heading; noise of sigma (normalised units, and g) when rng is given.
std::unique_ptr<core::Dataset> yaw_data(int count, core::Pcg32* rng, double sigma) {
  auto d = std::make_unique<core::Dataset>();
  d->count = static_cast<uint32_t>(count);
  d->acc_scale = kAccScale;
  const double* t = kTruth;
  const double a[3][3] = {{1 - t[3], 0, 0}, {-t[4], 1 - t[5], 0}, {-t[6], -t[7], 1 - t[8]}};
  const double field[3] = {std::cos(kInclination * kRad), 0.0, std::sin(kInclination * kRad)};
  const double down[3] = {0.0, 0.0, 1.0};  // PROTOCOL.md: +1 g on z when level
  for (int i = 0; i < count; ++i) {
    const double h = i * 720.0 / count * kRad, p = 2.0 * std::sin(i * 0.013) * kRad,
                 r = 2.0 * std::cos(i * 0.029) * kRad;
    double x[3], g[3];
    to_body(field, h, p, r, x);
    to_body(down, h, p, r, g);
    // n = A⁻¹(x + Δx) by forward substitution: the reading the correction maps onto x.
    double n[3];
    n[0] = (x[0] + t[0]) / a[0][0];
    n[1] = (x[1] + t[1] - a[1][0] * n[0]) / a[1][1];
    n[2] = (x[2] + t[2] - a[2][0] * n[0] - a[2][1] * n[1]) / a[2][2];
    core::RawSample& s = d->samples[i];
    for (int k = 0; k < 3; ++k) {
      const double nk = n[k] + (rng ? sigma * ahrs::test::gaussian(*rng) : 0.0);
      const double gk = g[k] + (rng ? 0.003 * ahrs::test::gaussian(*rng) : 0.0);
      s.mag[k] = static_cast<int16_t>(std::lround(kNorm.centre[k] + kNorm.scale * nk));
      s.acc[k] = static_cast<int16_t>(std::lround(gk / kAccScale));
    }
  }
  return d;
}

core::Genes horizontal() {
  core::Genes g{};
  for (int j = 0; j < 9; ++j) g.s[j] = static_cast<float>(kTruth[j]);
  g.s[core::kDx2] = g.s[core::kK20] = g.s[core::kK21] = 0.0f;
  return g;
}

core::VerticalSettings settings() {
  core::VerticalSettings s;
  s.sin_inclination = static_cast<float>(std::sin(kInclination * kRad));
  return s;
}

// Stage 1 alone: the vertical genes from the dip, the horizontal ones kept.
core::VerticalSettings stage1() {
  core::VerticalSettings s = settings();
  s.joint_weight = 0.0f;
  return s;
}

// The dataset as the host's estimators take it: normalised readings, gravity directions (zero
// where the accelerometer is off 1 g by more than the tolerance 0.1).
void host_view(const core::Dataset& data, std::vector<est::Vec3d>& n, std::vector<est::Vec3d>& g) {
  for (uint32_t i = 0; i < data.count; ++i) {
    const core::RawSample& s = data.samples[i];
    est::Vec3d v{}, a{};
    for (int k = 0; k < 3; ++k) {
      v[k] = (s.mag[k] - static_cast<double>(kNorm.centre[k])) / kNorm.scale;
      a[k] = s.acc[k] * static_cast<double>(kAccScale);
    }
    const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& c : a) c = std::fabs(len - 1.0) <= 0.1 ? c / len : 0.0;
    n.push_back(v);
    g.push_back(a);
  }
}

TEST(Vertical, RecoversTheVerticalGenesFromTheDip) {
  const auto data = yaw_data(2048, nullptr, 0.0);
  core::VerticalResult r;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, horizontal(), stage1(), r), core::Status::ok);
  EXPECT_EQ(r.samples, 2048u);
  EXPECT_EQ(r.joint_passes, 0u);
  // int16 counts at 1500 per unit: a reading is quantised to 3e-4 of the field (1e-5 measured).
  EXPECT_NEAR(r.genes.s[core::kDx2], kTruth[2], 1e-4);
  EXPECT_NEAR(r.genes.s[core::kK20], kTruth[6], 1e-4);
  EXPECT_NEAR(r.genes.s[core::kK21], kTruth[7], 1e-4);
  EXPECT_EQ(r.genes.s[core::kK22], 0.0f);
  for (int j : {0, 1, 3, 4, 5}) EXPECT_EQ(r.genes.s[j], horizontal().s[j]) << j;
  EXPECT_LT(r.rms, 1e-3f);
  EXPECT_GT(r.passes, 2u);
  EXPECT_LT(r.passes, core::kVerticalPasses);  // converged before the last pass

  // From the horizontal genes alone the dip is off by degrees: the fit had something to find.
  const core::Coeffs c0 = core::coeffs_of(horizontal());
  double sse0 = 0.0;
  for (uint32_t i = 0; i < data->count; ++i) {
    const core::Vec3f x = core::corrected(c0, core::normalised(kNorm, 1.0f / kNorm.scale,
                                                               data->samples[i]));
    const float len = std::sqrt(core::norm2(x));
    const double d = core::dip_cosine(x, len, core::gravity_direction(*data, i, 0.1f)) -
                     settings().sin_inclination;
    sse0 += d * d;
  }
  EXPECT_GT(std::sqrt(sse0 / data->count), 0.03);  // 0.039 in the sine: 5.5° of dip
  // Out of passes before the step is negligible: the fit does not claim an answer.
  core::VerticalSettings one = stage1();
  one.passes = 1;
  core::VerticalResult start;
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), one, start),
            core::Status::degenerate_data);
}

TEST(Vertical, AgreesWithTheHostsDoublePrecisionTwins) {
  core::Pcg32 rng(7, 1);
  const auto data = yaw_data(4096, &rng, 0.016);
  std::vector<est::Vec3d> n, g;
  host_view(*data, n, g);
  est::Genes9 h{};
  for (int j = 0; j < 9; ++j) h[j] = horizontal().s[j];

  core::VerticalResult r;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, horizontal(), stage1(), r), core::Status::ok);
  const est::YawVerticalFit twin = est::fit_yaw_vertical(n, g, h, kInclination);
  ASSERT_EQ(twin.why(), "");
  EXPECT_EQ(static_cast<int>(r.samples), twin.samples);
  for (int j : {core::kDx2, core::kK20, core::kK21})
    EXPECT_NEAR(r.genes.s[j], twin.genes[j], 1e-5) << core::kGeneNames[j];
  // Noise of 0.016 of the field still leaves the truth within a hundredth (0.0045 measured).
  EXPECT_NEAR(r.genes.s[core::kDx2], kTruth[2], 1e-2);

  // Both stages against the host's two fits one after the other.
  core::VerticalResult both;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, horizontal(), settings(), both), core::Status::ok);
  const est::YawVerticalFit joint = est::fit_yaw_joint(n, g, twin.genes, kInclination);
  ASSERT_EQ(joint.why(), "");
  EXPECT_GT(both.joint_passes, 1u);
  EXPECT_EQ(both.passes, r.passes + both.joint_passes);
  for (int j = 0; j < 8; ++j)
    EXPECT_NEAR(both.genes.s[j], joint.genes[j], 1e-5) << core::kGeneNames[j];
  EXPECT_EQ(both.genes.s[core::kK22], 0.0f);
}

TEST(Vertical, SlicedAsOnTheBoardIsTheOneCallBitForBit) {
  core::Pcg32 rng(11, 1);
  const auto data = yaw_data(3000, &rng, 0.016);
  core::VerticalResult whole;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, horizontal(), settings(), whole), core::Status::ok);
  core::VerticalRun run;
  ASSERT_EQ(run.start(*data, kNorm, horizontal(), settings()), core::Status::ok);
  int slices = 0;
  while (!run.step(100)) ++slices;
  EXPECT_GT(slices, 60);
  core::VerticalResult sliced;
  ASSERT_EQ(run.finish(sliced), core::Status::ok);
  for (int j = 0; j < 9; ++j)
    EXPECT_EQ(std::bit_cast<uint32_t>(sliced.genes.s[j]), std::bit_cast<uint32_t>(whole.genes.s[j]));
  EXPECT_EQ(std::bit_cast<uint32_t>(sliced.rms), std::bit_cast<uint32_t>(whole.rms));
  EXPECT_EQ(sliced.passes, whole.passes);
}

// The horizontal start a sphere fit of level data leaves: the truth's horizontal correction
// scaled by kShort, A and Δx together (the tests below say why it comes out that short).
constexpr float kShort = 0.6f;
core::Genes shortened_start() {
  core::Genes g = horizontal();
  g.s[core::kDx0] *= kShort;
  g.s[core::kDx1] *= kShort;
  for (int j : {core::kK00, core::kK11}) g.s[j] = 1.0f - kShort * (1.0f - g.s[j]);
  g.s[core::kK10] *= kShort;
  return g;
}

// As after a sphere fit of level data: the GA's horizontal correction is too short (here 0.6 of
// the truth, A and Δx scaled together) because the vertical reading it leaves alone made up the
// magnitude. The vertical fit follows the dip, so the corrected field comes out 0.6 of the truth
// in every direction; vertical_result takes that into the normalisation's scale. (Not exactly:
// q·X needs k22 = 1 - q, which stays 0, and the wobble's vertical reading is not constant, so
// the dip's sine misfit is 9.4e-4 rms (0.13°), up to 0.3° and 1.2% in magnitude on single
// samples, measured; a full step from this start overshoots, which the step halving catches.)
TEST(Vertical, TheResultIsOfUnitMeanMagnitudeWithTheSameDirections) {
  const auto data = yaw_data(2048, nullptr, 0.0);
  const float q = kShort;
  const core::Genes shortened = shortened_start();
  core::VerticalResult v;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, shortened, stage1(), v), core::Status::ok);
  core::GaResult io{};
  io.genes = shortened;
  io.norm = kNorm;
  core::GaSettings gs = core::preset_paper();
  ASSERT_EQ(core::vertical_result(*data, gs, v, io), core::Status::ok);
  EXPECT_NEAR(io.norm.scale, kNorm.scale * q, kNorm.scale * 2e-3);
  EXPECT_EQ(io.norm.centre[2], kNorm.centre[2]);
  EXPECT_LT(v.rms, 1.5e-3f);
  EXPECT_LT(io.fitness.rms, 1e-2f);
  // The corrected field of every sample is the truth's: the field at 66° below the horizontal.
  const float inv = 1.0f / io.norm.scale;
  for (uint32_t i = 0; i < data->count; i += 97) {
    const core::Vec3f x = core::correct(io.genes, core::normalised(io.norm, inv, data->samples[i]));
    const core::Vec3f g = core::gravity_direction(*data, i, 0.1f);
    const double len = std::sqrt(double{x.x} * x.x + double{x.y} * x.y + double{x.z} * x.z);
    EXPECT_NEAR(len, 1.0, 1.5e-2) << i;
    EXPECT_NEAR(std::asin((x.x * g.x + x.y * g.y + x.z * g.z) / len) / kRad, kInclination, 0.4)
        << i;
  }
}

// The same short horizontal start, both stages: the magnitude, fitted with the dip, gives the
// horizontal genes back as well, and every gene but k22 is the truth's. Stage 1 alone cannot:
// it keeps the horizontal genes it was given.
TEST(Vertical, TheJointStageFitsTheHorizontalGenesWithTheVertical) {
  const auto data = yaw_data(2048, nullptr, 0.0);
  const core::Genes shortened = shortened_start();
  core::VerticalResult v;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, shortened, settings(), v), core::Status::ok);
  EXPECT_LT(v.joint_passes, core::kVerticalPasses);
  for (int j = 0; j < 8; ++j) EXPECT_NEAR(v.genes.s[j], kTruth[j], 2e-4) << core::kGeneNames[j];
  EXPECT_LT(v.rms, 2e-4f);
  core::VerticalResult alone;
  ASSERT_EQ(core::fit_vertical(*data, kNorm, shortened, stage1(), alone), core::Status::ok);
  EXPECT_GT(std::fabs(alone.genes.s[core::kDx0] - kTruth[0]), 0.04);
}

// The sphere fit of level data puts the centre in the plane of the samples, so their raw
// directions about it are a horizontal circle, while the corrected field's are the narrow cone
// about the vertical that a level board must give (half-angle 90° - 66°). vertical_result must
// not take that for every sample corrected to one point (check_solution's spread test): it did,
// and the board called a good yaw-only run under QEMU (pitch and roll within ±3°) degenerate.
TEST(Vertical, ALevelBoardsConeOfDirectionsIsNoCollapse) {
  const auto data = yaw_data(2048, nullptr, 0.0);
  core::Normalisation in_plane = kNorm;
  double z = 0.0;
  for (uint32_t i = 0; i < data->count; ++i) z += data->samples[i].mag[2];
  in_plane.centre[2] = static_cast<float>(z / data->count);
  // The horizontal start passes check_solution about that centre, as the GA's result must.
  ASSERT_EQ(core::check_solution(horizontal(), *data, in_plane), core::Status::ok);
  core::VerticalResult v;
  ASSERT_EQ(core::fit_vertical(*data, in_plane, horizontal(), settings(), v), core::Status::ok);
  core::GaResult io{};
  io.genes = horizontal();
  io.norm = in_plane;
  EXPECT_EQ(core::vertical_result(*data, core::preset_paper(), v, io), core::Status::ok);
  const float inv = 1.0f / io.norm.scale;
  for (uint32_t i = 0; i < data->count; i += 97) {
    const core::Vec3f x = core::correct(io.genes, core::normalised(io.norm, inv, data->samples[i]));
    const core::Vec3f g = core::gravity_direction(*data, i, 0.1f);
    const double len = std::sqrt(double{x.x} * x.x + double{x.y} * x.y + double{x.z} * x.z);
    EXPECT_NEAR(std::asin((x.x * g.x + x.y * g.y + x.z * g.z) / len) / kRad, kInclination, 0.4)
        << i;
  }
  // What it must still refuse: a diagonal of I - K near 0 (here from a k00 the fit was handed).
  core::GaResult bad{};
  bad.genes = horizontal();
  bad.norm = in_plane;
  core::VerticalResult singular = v;
  singular.genes.s[core::kK00] = 0.99f;
  EXPECT_EQ(core::vertical_result(*data, core::preset_paper(), singular, bad),
            core::Status::degenerate_solution);
  // And the horizontal rows collapsed, which the joint stage could make of them (it fits them
  // too): every sample's x and y corrected near one point, each diagonal of I - K still 0.1.
  core::GaResult collapsed{};
  collapsed.genes = horizontal();
  collapsed.norm = in_plane;
  core::VerticalResult shrunk = v;
  shrunk.genes.s[core::kK00] = shrunk.genes.s[core::kK11] = 0.9f;
  shrunk.genes.s[core::kDx0] = 3.0f;
  EXPECT_EQ(core::vertical_result(*data, core::preset_paper(), shrunk, collapsed),
            core::Status::degenerate_solution);
}

TEST(Vertical, RefusesWhatItCannotUse) {
  const auto data = yaw_data(512, nullptr, 0.0);
  core::VerticalResult r;
  core::VerticalSettings s = settings();
  s.sin_inclination = 1.0f;  // the field straight down: no horizontal field, no heading
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), s, r), core::Status::invalid_settings);
  s.sin_inclination = std::nanf("");
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), s, r), core::Status::invalid_settings);
  s = settings();
  s.passes = 0;
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), s, r), core::Status::invalid_settings);
  s = settings();
  s.joint_weight = -1.0f;
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), s, r), core::Status::invalid_settings);
  s.joint_weight = std::nanf("");
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), s, r), core::Status::invalid_settings);
  // Without an accelerometer there is no dip to fit.
  data->acc_scale = 0.0f;
  EXPECT_EQ(core::fit_vertical(*data, kNorm, horizontal(), settings(), r),
            core::Status::too_few_samples);
  // A step or finish without a start.
  core::VerticalRun idle;
  EXPECT_TRUE(idle.step(64));
  EXPECT_EQ(idle.finish(r), core::Status::not_running);
}

}  // namespace
