#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ahrs/swing/swing.hpp"

using namespace ahrs::swing;

namespace {
constexpr double kRad = 3.14159265358979323846 / 180.0;

std::vector<double> errors_for(const Coefficients& c, const std::vector<double>& h) {
  std::vector<double> e;
  for (double x : h) e.push_back(deviation(c, x));
  return e;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(Angles, WrapAndError) {
  EXPECT_DOUBLE_EQ(wrap360(-10), 350);
  EXPECT_DOUBLE_EQ(wrap360(360), 0);
  EXPECT_DOUBLE_EQ(wrap360(725), 5);
  EXPECT_DOUBLE_EQ(wrap180(180), 180);
  EXPECT_DOUBLE_EQ(wrap180(-180), 180);
  EXPECT_DOUBLE_EQ(wrap180(190), -170);
  // Table 4 of the paper: reference 80, AHRS 77 -> +3; reference 35, AHRS 36 -> -1.
  EXPECT_DOUBLE_EQ(heading_error(80, 77), 3);
  EXPECT_DOUBLE_EQ(heading_error(35, 36), -1);
  // Across north: reference 1, AHRS 359 -> +2, not -358.
  EXPECT_DOUBLE_EQ(heading_error(1, 359), 2);
  EXPECT_DOUBLE_EQ(heading_error(359, 1), -2);
}

TEST(Circular, MeanAcrossNorth) {
  const std::vector<double> a = {359, 1, 358, 2, 0};
  const CircularStats s = circular_mean(a);
  EXPECT_NEAR(wrap180(s.mean_deg), 0.0, 1e-9);
  EXPECT_NEAR(s.spread_deg, std::sqrt((1 + 1 + 4 + 4 + 0) / 5.0), 0.01);
  const std::vector<double> b = {350, 10};
  EXPECT_NEAR(circular_mean(b).mean_deg, 0.0, 1e-9);  // an arithmetic mean would say 180
  const std::vector<double> c = {90, 100};
  EXPECT_NEAR(circular_mean(c).mean_deg, 95.0, 1e-9);
  const std::vector<double> none;
  EXPECT_THROW(circular_mean(none), ahrs::Error);
  const std::vector<double> opposite = {0, 180};
  EXPECT_THROW(circular_mean(opposite), ahrs::Error);
}

TEST(Deviation, EightEquallySpacedHeadingsByHand) {
  // Eight equally spaced headings (the paper's: 350, 35, ..., 305 are 45° apart): the normal
  // equations are diagonal, so each coefficient is a weighted mean, computed here by hand:
  // A = mean(δ), B = 2·mean(δ sin h), C = 2·mean(δ cos h), D = 2·mean(δ sin 2h),
  // E = 2·mean(δ cos 2h).
  const std::vector<double> h = {350, 35, 80, 125, 170, 215, 260, 305};
  const std::vector<double> e = {0, -1, 3, 0, 3, 0, 3, -2};  // Table 4's errors
  double A = 0, B = 0, C = 0, D = 0, E = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    A += e[i] / 8;
    B += 2 * e[i] * std::sin(h[i] * kRad) / 8;
    C += 2 * e[i] * std::cos(h[i] * kRad) / 8;
    D += 2 * e[i] * std::sin(2 * h[i] * kRad) / 8;
    E += 2 * e[i] * std::cos(2 * h[i] * kRad) / 8;
  }
  const Coefficients c = fit_deviation(h, e);
  EXPECT_NEAR(c.A, A, 1e-9);
  EXPECT_NEAR(c.B, B, 1e-9);
  EXPECT_NEAR(c.C, C, 1e-9);
  EXPECT_NEAR(c.D, D, 1e-9);
  EXPECT_NEAR(c.E, E, 1e-9);
  EXPECT_NEAR(c.A, 0.75, 1e-12);  // Table 4: mean error 6/8
}

TEST(Deviation, IrregularHeadingsRecoverKnownCoefficients) {
  // Errors generated from known coefficients at irregular headings: exactly recovered.
  const Coefficients truth{-2.0, 1.5, -0.7, 0.4, 0.25};
  const std::vector<double> h = {3, 47, 101, 158, 199, 244, 290, 331, 12.5};
  const Coefficients c = fit_deviation(h, errors_for(truth, h));
  EXPECT_NEAR(c.A, truth.A, 1e-9);
  EXPECT_NEAR(c.B, truth.B, 1e-9);
  EXPECT_NEAR(c.C, truth.C, 1e-9);
  EXPECT_NEAR(c.D, truth.D, 1e-9);
  EXPECT_NEAR(c.E, truth.E, 1e-9);
}

TEST(Deviation, TooFewOrPoorlySpreadHeadingsAreClearErrors) {
  const std::vector<double> four = {0, 90, 180, 270};
  const std::vector<double> e4 = {1, 1, 1, 1};
  EXPECT_THROW(fit_deviation(four, e4), ahrs::Error);
  const std::vector<double> cluster = {10, 12, 14, 16, 18, 20};
  const std::vector<double> e6 = {1, 1, 1, 1, 1, 1};
  try {
    fit_deviation(cluster, e6);
    FAIL() << "a cluster of headings must be refused";
  } catch (const ahrs::Error& x) {
    EXPECT_NE(std::string(x.what()).find("spread"), std::string::npos);
  }
}

TEST(Summary, RmsMaxMeanAndPassFail) {
  std::vector<Row> rows;
  const std::vector<double> h = {350, 35, 80, 125, 170, 215, 260, 305};
  const std::vector<double> e = {0, -1, 3, 0, 3, 0, 3, -2};
  for (size_t i = 0; i < h.size(); ++i) rows.push_back({h[i], wrap360(h[i] - e[i]), e[i], 0, ""});
  const Summary s = summarise(rows, Limits{1.0, 3.0});
  EXPECT_NEAR(s.rms, std::sqrt(32.0 / 8), 1e-12);  // the paper's swing: 2.0° RMS
  EXPECT_DOUBLE_EQ(s.max_abs, 3.0);
  EXPECT_DOUBLE_EQ(s.mean, 0.75);
  EXPECT_FALSE(s.pass);  // fails the paper's own 1° RMS requirement
  EXPECT_TRUE(summarise(rows, Limits{2.5, 3.0}).pass);
  EXPECT_FALSE(summarise(rows, Limits{2.5, 2.9}).pass);
}

TEST(Limits, Parse) {
  const Limits l = parse_limits("rms=0.5,max=1");
  EXPECT_DOUBLE_EQ(l.rms, 0.5);
  EXPECT_DOUBLE_EQ(l.max, 1.0);
  EXPECT_DOUBLE_EQ(parse_limits("max=2").rms, 1.0);
  EXPECT_THROW(parse_limits("rms"), ahrs::Error);
  EXPECT_THROW(parse_limits("rms=-1"), ahrs::Error);
  EXPECT_THROW(parse_limits("mean=1"), ahrs::Error);
  EXPECT_THROW(parse_limits("rms=abc"), ahrs::Error);
}

TEST(Reference, DefaultIsThePapersTable) {
  const auto r = default_reference();
  ASSERT_EQ(r.size(), 8u);
  EXPECT_DOUBLE_EQ(r[0].heading_deg, 350);
  EXPECT_DOUBLE_EQ(r[7].heading_deg, 305);
}

TEST(Reference, ReadsCsvAndNamesBadLines) {
  const auto good = write_temp("ahrs_ref_good.csv", "label,reference_deg\nN,0\nE, 90\n# c\nS,180\n");
  const auto r = read_reference(good);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[1].label, "E");
  EXPECT_DOUBLE_EQ(r[1].heading_deg, 90);
  const auto bad = write_temp("ahrs_ref_bad.csv", "reference_deg\n10\n400\n");
  try {
    read_reference(bad);
    FAIL();
  } catch (const ahrs::Error& x) {
    EXPECT_NE(std::string(x.what()).find(":3:"), std::string::npos) << x.what();
  }
  const auto nohdr = write_temp("ahrs_ref_nohdr.csv", "heading\n10\n");
  EXPECT_THROW(read_reference(nohdr), ahrs::Error);
  EXPECT_THROW(read_reference("/nonexistent/ref.csv"), ahrs::Error);
}
