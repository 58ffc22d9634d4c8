// magcal simulate | magcal fit through the real binary: the JSON result, determinism, and raw
// units (µT around 48, counts around 2000) calibrated as well as unit data, judged against the
// truth file in normalised units.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/truth.hpp"
#include "run_magcal.hpp"

namespace {

using nlohmann::json;
using magcal_test::run_magcal;
using magcal_test::scratch;
namespace hostcal = ahrs::hostcal;

struct Simulated {
  std::string csv;  // path
  hostcal::Truth truth;
};

Simulated simulate(const std::string& name, std::vector<std::string> args) {
  Simulated s;
  s.csv = (scratch() / (name + ".csv")).string();
  const std::string truth = (scratch() / (name + ".json")).string();
  args.insert(args.begin(), "simulate");
  for (const std::string& a : {std::string("--out"), s.csv, std::string("--truth"), truth})
    args.push_back(a);
  const magcal_test::Run r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  s.truth = hostcal::read_truth(truth);
  return s;
}

json fit(const std::vector<std::string>& args) {
  std::vector<std::string> all{"fit"};
  all.insert(all.end(), args.begin(), args.end());
  const magcal_test::Run r = run_magcal(all);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return json::parse(r.out);
}

// Largest |error| over the nine correction parameters in normalised units: the fit's input-unit
// correction divided by the field strength (I - K_n = F·(I - K), bias_n = bias) against the
// truth's correction_normalised.
double max_error(const json& j, const hostcal::Truth& t) {
  const double f = t.field_strength;
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    worst = std::max(worst, std::fabs(j["bias"][i].get<double>() - t.correction_normalised.bias[i]));
    for (int k = 0; k <= i; ++k) {
      const double id = i == k ? 1.0 : 0.0;
      const double kn = id - f * (id - j["K"][i][k].get<double>());
      worst = std::max(worst, std::fabs(kn - t.correction_normalised.K[i][k]));
    }
  }
  return worst;
}

// mean |1 - |X|| of the true correction on the same samples: the noise floor.
double floor_mean_abs(const Simulated& s) {
  const hostcal::Recording r = hostcal::read_csv(s.csv);
  double sum = 0.0;
  for (const hostcal::Vec3d& d : r.mag) {
    const hostcal::Vec3d c = hostcal::apply_correction(s.truth.correction, d);
    sum += std::fabs(1.0 - std::hypot(c[0], c[1], c[2]));
  }
  return sum / static_cast<double>(r.mag.size());
}

TEST(MagcalFit, ResultHasTheDocumentedFields) {
  const Simulated s = simulate("fields", {"--seed", "3"});
  const json j = fit({"--seed", "5", s.csv});
  EXPECT_EQ(j["method"], "ga");
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["solution"].size(), 9u);
  ASSERT_EQ(j["bias"].size(), 3u);
  ASSERT_EQ(j["K"].size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(j["K"][i].size(), 3u);
    for (int k = i + 1; k < 3; ++k) EXPECT_EQ(j["K"][i][k], 0.0);
  }
  EXPECT_EQ(j["normalisation"]["centre"].size(), 3u);
  EXPECT_GT(j["normalisation"]["scale"].get<double>(), 0.0);
  EXPECT_EQ(j["normalisation"]["source"], "sphere_fit");
  for (const char* f : {"sse", "rms", "mean_abs"}) EXPECT_GT(j["fitness"][f].get<double>(), 0.0);
  EXPECT_NEAR(j["fitness"]["rms"].get<double>(),
              std::sqrt(j["fitness"]["sse"].get<double>() / 4096.0), 1e-6);
  EXPECT_EQ(j["samples"], 4096);
  EXPECT_EQ(j["input_samples"], 4096);
  EXPECT_EQ(j["generations"], 7500);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_GT(j["elapsed_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["genes_at_bound"].size(), 0u);
  // The normalisation in input units is the counts form times the unit.
  const double u = j["normalisation"]["unit_per_count"].get<double>();
  EXPECT_DOUBLE_EQ(j["normalisation"]["scale"].get<double>(),
                   j["normalisation"]["scale_counts"].get<double>() * u);
}

TEST(MagcalFit, DeterministicAndSeedsDiffer) {
  const Simulated s = simulate("det", {"--seed", "4"});
  json a = fit({"--seed", "9", s.csv}), b = fit({"--seed", "9", s.csv}), c = fit({"--seed", "10", s.csv});
  for (json* j : {&a, &b, &c}) j->erase("elapsed_ms");
  EXPECT_EQ(a, b);
  EXPECT_NE(a["solution"], c["solution"]);
  // The simulator too: same seed, same bytes.
  EXPECT_EQ(run_magcal({"simulate", "--seed", "4"}).out, run_magcal({"simulate", "--seed", "4"}).out);
  EXPECT_EQ(run_magcal({"simulate", "--seed", "4"}).out, magcal_test::slurp(s.csv));
}

TEST(MagcalFit, ReadsStandardInput) {
  const Simulated s = simulate("stdin", {"--seed", "6"});
  const magcal_test::Run r = run_magcal({"fit", "-"}, s.csv);
  ASSERT_EQ(r.code, 0) << r.err;
  json piped = json::parse(r.out), direct = fit({s.csv});
  piped.erase("elapsed_ms");
  direct.erase("elapsed_ms");
  EXPECT_EQ(piped, direct);
}

// The paper preset in three units. Each must reach the target of every correction parameter
// within 0.01 of the truth (normalised units) and mean |1 - |X|| within 10% of the noise floor.
void expect_calibrated(const std::string& name, const std::vector<std::string>& sim_args) {
  for (const char* seed : {"1", "2"}) {
    std::vector<std::string> args = sim_args;
    args.insert(args.end(), {"--seed", seed});
    const Simulated s = simulate(name + seed, args);
    const json j = fit({s.csv});
    EXPECT_LE(max_error(j, s.truth), 0.01) << name << " seed " << seed;
    const double floor = floor_mean_abs(s);
    EXPECT_NEAR(j["fitness"]["mean_abs"].get<double>(), floor, 0.1 * floor) << name << seed;
  }
}

TEST(MagcalFit, UnitData) {
  expect_calibrated("unit", {});
}

TEST(MagcalFit, MicroteslaAround48) {
  const Simulated s = simulate("ut", {"--field-scale", "48", "--unit", "uT"});
  EXPECT_EQ(s.truth.unit, "uT");
  EXPECT_EQ(s.truth.field_strength, 48.0);
  EXPECT_NEAR(s.truth.noise_sigma, 0.024 * 48, 1e-12);  // the preset scales with the field
  EXPECT_NEAR(s.truth.distortion_bias[0], 24.0, 1e-12);
  expect_calibrated("ut", {"--field-scale", "48", "--unit", "uT"});
}

TEST(MagcalFit, CountsAround2000) {
  const Simulated s = simulate("counts", {"--field-scale", "2000", "--unit", "counts"});
  const hostcal::Recording r = hostcal::read_csv(s.csv);
  for (const hostcal::Vec3d& d : r.mag)
    for (double v : d) ASSERT_EQ(v, std::round(v));  // raw counts are integers
  EXPECT_EQ(fit({s.csv})["normalisation"]["unit_per_count"], 1.0);
  expect_calibrated("counts", {"--field-scale", "2000", "--unit", "counts"});
}

TEST(MagcalFit, CustomDistortionWithMisalignment) {
  const Simulated s = simulate("custom", {"--K", "0.1,0.05,-0.1,-0.04,0.06,0.2", "--bias",
                                          "12,-20,30", "--field-scale", "50", "--unit", "uT"});
  EXPECT_EQ(s.truth.preset, "custom");
  EXPECT_EQ(s.truth.distortion_K[2][1], 0.06);
  EXPECT_EQ(s.truth.distortion_bias[1], -20.0);
  EXPECT_LE(max_error(fit({s.csv}), s.truth), 0.01);
}

TEST(MagcalFit, GivenFieldStrength) {
  const Simulated s = simulate("field", {"--field-scale", "48", "--unit", "uT"});
  const json j = fit({"--field", "48", s.csv});
  EXPECT_EQ(j["normalisation"]["source"], "field");
  EXPECT_NEAR(j["normalisation"]["scale"].get<double>(), 48.0, 1e-4);
  EXPECT_LE(max_error(j, s.truth), 0.01);
}

TEST(MagcalFit, LongRecordingsAreSubsampledShortOnesUseThemAll) {
  const Simulated big = simulate("big", {"--samples", "10000"});
  const json j = fit({big.csv});
  EXPECT_EQ(j["samples"], 4096);
  EXPECT_EQ(j["input_samples"], 10000);
  EXPECT_LE(max_error(j, big.truth), 0.01);
  // Fewer samples than the GA's subset of 64: every generation sees them all.
  const Simulated small = simulate("small", {"--samples", "40", "--noise", "0"});
  const json k = fit({"--generations", "2000", small.csv});
  EXPECT_EQ(k["samples"], 40);
  EXPECT_EQ(k["subset"], 40);
  EXPECT_LE(max_error(k, small.truth), 0.01);
}

}  // namespace
