// Each export format read back by an independent reader, applied to simulated data as the
// autopilot applies it, against the project's own correction D - K·D - bias.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ahrs/export/export.hpp"
#include "readers.hpp"

namespace {

using namespace ahrs::exportcal;
using namespace export_test;

// Samples whose exact correction lies on the unit sphere: D = (I - K)⁻¹·(u + bias), u uniform
// over the sphere (the true field in every orientation, through the distortion).
std::vector<Vec3d> simulate(const Calibration& cal, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Vec3d> out;
  for (int i = 0; i < n; ++i) {
    Vec3d u{g(rng), g(rng), g(rng)};
    const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    Vec3d y{};
    for (int k = 0; k < 3; ++k) y[k] = u[k] / len + cal.bias[k];
    // Forward substitution through the lower-triangular I - K.
    Vec3d d{};
    for (int r = 0; r < 3; ++r) {
      double s = y[r];
      for (int c = 0; c < r; ++c) s += cal.K[r][c] * d[c];
      d[r] = s / (1.0 - cal.K[r][r]);
    }
    out.push_back(d);
  }
  return out;
}

Vec3d correct(const Calibration& cal, const Vec3d& d) {
  Vec3d c{};
  for (int r = 0; r < 3; ++r) {
    c[r] = d[r] - cal.bias[r];
    for (int k = 0; k < 3; ++k) c[r] -= cal.K[r][k] * d[k];
  }
  return c;
}

Vec3d transpose_times(const Mat3d& m, const Vec3d& v) {
  Vec3d r{};
  for (int i = 0; i < 3; ++i) r[i] = m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2];
  return r;
}

double distance(const Vec3d& a, const Vec3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

// A board in µT (field about 50 µT) with strong, non-symmetric soft iron: the GA's K in input
// units is I - A/50 with A lower-triangular.
Calibration skewed() {
  Calibration c;
  const double a[3][3] = {{1.10, 0, 0}, {0.12, 0.93, 0}, {-0.08, 0.15, 1.04}};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K[r][k] = (r == k ? 1.0 : 0.0) - a[r][k] / 50.0;
  c.bias = {0.31, -0.22, 0.45};
  c.gauss_per_unit = 0.01;
  c.unit_name = "uT";
  c.source = "test.";
  return c;
}

Calibration diagonal() {
  Calibration c = skewed();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < r; ++k) c.K[r][k] = 0.0;
  return c;
}

// The export's corrected field e_i (gauss) against the original c_i: e_i / scale = Rᵀ·c_i to
// 1e-6 (c is the unit sphere), the rotation seen in the data is R, and the file prints its angle.
void expect_symmetric_export(const Calibration& cal, Format f) {
  const std::string text = render(f, cal);
  const SymmetricForm s = symmetric_form(cal);
  const auto p = f == Format::ardupilot ? read_parm(text) : read_qgc(text);
  const std::vector<Vec3d> raw = simulate(cal, 500, 7);
  std::vector<Vec3d> exported, original;
  double worst = 0.0;
  for (const Vec3d& d : raw) {
    const Vec3d dg{d[0] * cal.gauss_per_unit, d[1] * cal.gauss_per_unit, d[2] * cal.gauss_per_unit};
    Vec3d e = f == Format::ardupilot ? apply_ardupilot(p, dg) : apply_px4(p, dg);
    for (double& x : e) x /= s.scale;
    const Vec3d c = correct(cal, d);
    worst = std::max(worst, distance(e, transpose_times(s.R, c)));
    exported.push_back(e);
    original.push_back(c);
  }
  EXPECT_LT(worst, 1e-6) << format_name(f);
  const Mat3d seen = best_rotation(exported, original);  // original ≈ R·exported
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(seen[i][j], s.R[i][j], 1e-6) << format_name(f);
  EXPECT_NEAR(printed_rotation_deg(text), rotation_angle_deg(seen), 1e-4) << text;
}

TEST(Export, ArduPilotRoundTripsUpToTheDroppedRotation) {
  const Calibration cal = skewed();
  expect_symmetric_export(cal, Format::ardupilot);
  EXPECT_GT(symmetric_form(cal).rotation_deg, 1.0);  // the case is not the trivial one
}

TEST(Export, Px4RoundTripsUpToTheDroppedRotation) {
  expect_symmetric_export(skewed(), Format::px4);
}

TEST(Export, DiagonalSoftIronIsExactWithoutRotation) {
  const Calibration cal = diagonal();
  EXPECT_EQ(symmetric_form(cal).rotation_deg, 0.0);
  expect_symmetric_export(cal, Format::ardupilot);
  expect_symmetric_export(cal, Format::px4);
  EXPECT_EQ(printed_rotation_deg(render(Format::px4, cal)), 0.0);
}

TEST(Export, CHeaderIsTheExactCorrection) {
  const Calibration cal = skewed();
  const std::vector<double> f = read_c_floats(render(Format::c, cal));
  double worst = 0.0;
  for (const Vec3d& d : simulate(cal, 500, 9)) worst = std::max(worst, distance(apply_c(f, d), correct(cal, d)));
  // float constants: 9 digits, about 1e-7 of |corrected| = 1.
  EXPECT_LT(worst, 1e-6);
}

TEST(Export, SymmetricFormsNeedThePhysicalUnit) {
  Calibration cal = skewed();
  cal.gauss_per_unit = 0.0;
  EXPECT_THROW(render(Format::ardupilot, cal), ahrs::Error);
  EXPECT_THROW(render(Format::px4, cal), ahrs::Error);
  EXPECT_NO_THROW(render(Format::c, cal));
}

TEST(Export, MirroringOrSingularCorrectionIsRefused) {
  Calibration cal = skewed();
  cal.K[1][1] = 1.0;  // I - K singular
  EXPECT_THROW(symmetric_form(cal), ahrs::Error);
  cal.K[1][1] = 2.0;  // one axis flipped
  EXPECT_THROW(symmetric_form(cal), ahrs::Error);
}

TEST(Export, UncalibratedEntriesAreRefused) {
  nlohmann::json j = {{"K", {{0.1, 0, 0}, {0.0, 0.1, 0}, {nullptr, nullptr, nullptr}}},
                      {"bias", {0.1, 0.2, nullptr}}};
  try {
    (void)calibration_from_json(j);
    FAIL() << "accepted a null K";
  } catch (const ahrs::Error& e) {
    EXPECT_NE(std::string(e.what()).find("K[2][0] is not calibrated"), std::string::npos) << e.what();
  }
  EXPECT_THROW(calibration_from_json(nlohmann::json::object()), ahrs::Error);
}

TEST(Export, UnitsAndFormatNames) {
  EXPECT_EQ(gauss_per_unit("uT").value(), 0.01);
  EXPECT_EQ(gauss_per_unit("mgauss").value(), 0.001);
  EXPECT_FALSE(gauss_per_unit("furlong").has_value());
  for (const char* n : {"json", "ardupilot", "px4", "c"})
    EXPECT_STREQ(format_name(parse_format(n).value()), n);
  EXPECT_FALSE(parse_format("mavlink").has_value());
}

}  // namespace
