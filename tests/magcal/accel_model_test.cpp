// magcal fit with the accelerometer term, reduced models and the core's quality gates, through
// the real binary on CSV from `magcal simulate --envelope` (a vehicle that cannot tumble) and on
// small fixtures in tests/magcal/data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ahrs/hostcal/truth.hpp"
#include "run_magcal.hpp"

namespace {

using nlohmann::json;
using MRun = magcal_test::Run;
using magcal_test::run_magcal;
using magcal_test::scratch;
namespace fs = std::filesystem;

std::string fixture(const std::string& name) {
  return (fs::path(AHRS_SOURCE_DIR) / "tests" / "magcal" / "data" / name).string();
}

// A vehicle recording (µT, 50 µT field scale) and its truth; noise in µT when given.
std::string vehicle(const std::string& name, const std::string& envelope, const char* noise = nullptr) {
  const std::string csv = (scratch() / (name + ".csv")).string();
  std::vector<std::string> args{"simulate", "--envelope", envelope, "--seed", "5",
                                "--field-scale", "50", "--out", csv,
                                "--truth", (scratch() / (name + ".json")).string()};
  if (noise) {
    args.push_back("--noise");
    args.push_back(noise);
  }
  const MRun r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return csv;
}

json fit_ok(std::vector<std::string> args) {
  args.insert(args.begin(), "fit");
  const MRun r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return r.code == 0 ? json::parse(r.out) : json::object();
}

// Largest |error| against the truth file over the rows given: K, and bias in units of the field.
double max_error(const json& j, const std::string& csv, int rows = 3) {
  const ahrs::hostcal::Truth t =
      ahrs::hostcal::read_truth(csv.substr(0, csv.size() - 4) + ".json");
  double e = 0;
  for (int i = 0; i < rows; ++i) {
    e = std::max(e, std::abs(j["bias"][i].get<double>() - t.correction.bias[i]) / 50.0);
    for (int k = 0; k <= i; ++k)
      e = std::max(e, std::abs(j["K"][i][k].get<double>() - t.correction.K[i][k]));
  }
  return e;
}

TEST(MagcalAccel, TheTermMakesALimitedRotationCalibratable) {
  const std::string csv = vehicle("env30", "30");
  // Magnitude only: lm follows F towards the collapse and refuses (exit 3).
  const MRun plain = run_magcal({"fit", "--method", "lm", "--no-accel", csv});
  EXPECT_EQ(plain.code, 3) << plain.err;
  EXPECT_EQ(plain.out, "");
  // With ax, ay, az the term is on by default, for lm and ga, and the result is near the truth.
  for (const char* method : {"lm", "ga"}) {
    const json j = fit_ok({"--method", method, csv});
    ASSERT_TRUE(j.contains("accel_term")) << method;
    EXPECT_EQ(j["accel_term"]["weight"], 64.0) << method;
    EXPECT_EQ(j["accel_term"]["samples"], 4096) << method;
    EXPECT_EQ(j["model"], "full");
    EXPECT_EQ(j["fixed"], json::array());
    EXPECT_TRUE(j["quality"]["ok"].get<bool>());
    EXPECT_LT(max_error(j, csv), 0.03) << method;
  }
  const json weighted = fit_ok({"--method", "lm", "--accel-weight", "4", csv});
  EXPECT_EQ(weighted["accel_term"]["weight"], 4.0);
}

TEST(MagcalAccel, NoAccelMeansTheMagnitudeAlone) {
  const std::string csv = vehicle("env90", "90");
  const json j = fit_ok({"--method", "lm", "--no-accel", csv});
  EXPECT_TRUE(j["accel_term"].is_null());
  EXPECT_EQ(j["fitness"].contains("sse"), true);
  const json with = fit_ok({"--method", "lm", csv});
  EXPECT_FALSE(with["accel_term"].is_null());
  // A full tumble determines everything either way.
  EXPECT_LT(max_error(j, csv), 0.01);
  EXPECT_LT(max_error(with, csv), 0.01);
}

TEST(MagcalModel, YawModelReportsTheVerticalAsNotCalibrated) {
  // Yaw-only (±2° wobble) with a quarter of the paper's noise, so the residual gate passes.
  const std::string csv = vehicle("yaw", "2", "0.3");
  for (const char* model : {"yaw", "auto"}) {
    const json j = fit_ok({"--method", "lm", "--model", model, csv});
    EXPECT_EQ(j["model"], "yaw") << model;
    EXPECT_EQ(j["fitted"], (json{"dx0", "dx1", "k00", "k10", "k11"}));
    EXPECT_EQ(j["fixed"], (json{"dx2", "k20", "k21", "k22"}));
    for (int i : {2, 6, 7, 8}) EXPECT_TRUE(j["solution"][i].is_null()) << i;
    for (int i : {0, 1, 3, 4, 5}) EXPECT_TRUE(j["solution"][i].is_number()) << i;
    EXPECT_TRUE(j["bias"][2].is_null());
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(j["K"][2][k].is_null());
    EXPECT_TRUE(j["bias"][0].is_number());
    EXPECT_TRUE(j["K"][1][1].is_number());
    EXPECT_TRUE(j["accel_term"].is_string()) << j["accel_term"];  // said why it is not used
  }
  // Auto on a ±30° recording with the accelerometer fits all nine.
  EXPECT_EQ(fit_ok({"--method", "lm", "--model", "auto", vehicle("env30b", "30")})["model"],
            "full");
}

TEST(MagcalGates, TooLittleCoverageIsRefusedWithExitFourAndNoFile) {
  const std::string csv = vehicle("yaw_full", "2", "0.3");
  const std::string out = (scratch() / "refused.json").string();
  const MRun r = run_magcal({"fit", "--method", "lm", "--model", "full", "--out", out, csv});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("quality gate coverage: the samples cover too little"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(csv + ": method lm: "), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(out));
}

TEST(MagcalGates, ResidualAndRadiusGatesHaveTheirOwnSentences) {
  const std::string csv = vehicle("env90r", "90");
  // The simulator's samples are in random order, so the noise cannot be measured from
  // consecutive samples: the fixed limit alone applies, and the message says why.
  MRun r = run_magcal({"fit", "--method", "lm", "--residual-max", "0.001", csv});
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.err.find("could not be measured from consecutive samples"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("quality gate residual: the fit residual is above what the sensor's own "
                       "noise explains"),
            std::string::npos) << r.err;
  r = run_magcal({"fit", "--method", "lm", "--radius-range", "70,100", csv});
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.err.find("quality gate field_radius"), std::string::npos) << r.err;
  const std::string out = (scratch() / "ok.json").string();
  r = run_magcal({"fit", "--method", "lm", "--radius-range", "40,80", "--out", out, csv});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(json::parse(magcal_test::slurp(out))["quality"]["ok"].get<bool>());
}

TEST(MagcalModel, RlsHasNoReducedModel) {
  const MRun r = run_magcal({"fit", "--method", "rls", "--model", "yaw", vehicle("rls", "2")});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("rls fits only its own 6-coefficient model"), std::string::npos) << r.err;
}

TEST(MagcalAccelInput, BadAccelerometerDataNamesFileLineAndField) {
  MRun r = run_magcal({"fit", fixture("accel_bad_value.csv")});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "magcal: " + fixture("accel_bad_value.csv") +
                       ":8: field ay: 'abc' is not a number\n");
  r = run_magcal({"fit", fixture("accel_missing_az.csv")});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(":1: header lacks column 'az'"), std::string::npos) << r.err;
  // m/s² instead of g: no sample is within 1 g ± 0.1, said with the lines and the way out.
  r = run_magcal({"fit", fixture("accel_in_ms2.csv")});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "magcal: " + fixture("accel_in_ms2.csv") +
                       ":2-13: no sample has an accelerometer reading within 1 g +- 0.1 g "
                       "(columns ax, ay, az must be in g); use --no-accel\n");
  EXPECT_EQ(r.out, "");
}

}  // namespace
