// magcal fit --method lm with the accelerometer term corrects the O(σ²) bias that magnetometer
// noise gives the fit of a vehicle that cannot tumble (bench/README, "The accelerometer term on a
// vehicle that cannot tumble"), through the real binary on `magcal simulate --envelope` CSV checked
// against its truth file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "ahrs/hostcal/truth.hpp"
#include "run_magcal.hpp"

namespace {

using nlohmann::json;
using magcal_test::run_magcal;
using magcal_test::scratch;

// A ±envelope vehicle recording at the paper's noise (µT, 50 µT field) and its truth file.
std::string vehicle(const std::string& name, const std::string& envelope, const char* seed,
                    const char* noise = nullptr) {
  const std::string csv = (scratch() / (name + ".csv")).string();
  std::vector<std::string> args{"simulate", "--envelope", envelope, "--seed", seed,
                                "--field-scale", "50", "--out", csv,
                                "--truth", (scratch() / (name + ".json")).string()};
  if (noise) {
    args.push_back("--noise");
    args.push_back(noise);
  }
  const magcal_test::Run r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return csv;
}

json fit_lm(const std::string& csv, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"fit", "--method", "lm"};
  args.insert(args.end(), extra.begin(), extra.end());
  args.push_back(csv);
  const magcal_test::Run r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? json::parse(r.out) : json::object();
}

// The vertical row against the truth, where the noise bias is (k22 and dx2 off in the same
// direction on every seed; the horizontal genes are unbiased): the error of 1 - K[2][2] relative
// to its true value (K is in input units, near 1 - 1/60 here) plus that of bias[2] (in units of
// the corrected field, 1).
double vertical_error(const json& j, const std::string& csv) {
  const ahrs::hostcal::Truth t =
      ahrs::hostcal::read_truth(csv.substr(0, csv.size() - 4) + ".json");
  const double a = 1.0 - t.correction.K[2][2];
  return std::abs(j["K"][2][2].get<double>() - t.correction.K[2][2]) / a +
         std::abs(j["bias"][2].get<double>() - t.correction.bias[2]);
}

TEST(MagcalLmNoise, TheDefaultCorrectsTheNoiseBiasAtFifteenDegrees) {
  for (const char* seed : {"1", "2", "3"}) {
    const std::string csv = vehicle(std::string("env15_") + seed, "15", seed);
    const json plain = fit_lm(csv, {"--plain-lm"});
    const json corrected = fit_lm(csv);
    ASSERT_FALSE(plain.empty() || corrected.empty()) << seed;
    EXPECT_EQ(plain["lm_noise"], "off");
    EXPECT_EQ(corrected["lm_noise"], "weighted");
    EXPECT_FALSE(plain.contains("noise_sigma"));
    // σ as the residual implies, normalised units: the simulator's 0.024 of the field scale
    // reaches about 0.024 (the sphere fit's scale is near the field).
    EXPECT_NEAR(corrected["noise_sigma"].get<double>(), 0.024, 0.024 * 0.15) << seed;
    const double ep = vertical_error(plain, csv), ec = vertical_error(corrected, csv);
    std::printf("seed %s: vertical error plain %.4f, noise-weighted %.4f\n", seed, ep, ec);
    EXPECT_GT(ep, 0.08) << seed;
    EXPECT_LT(ec, 0.04) << seed;
    EXPECT_LT(ec, 0.5 * ep) << seed;
  }
}

TEST(MagcalLmNoise, TheNoiseAwareVariantAndItsSigma) {
  const std::string csv = vehicle("env30_aware", "30", "4");
  const json j = fit_lm(csv, {"--lm-noise", "aware"});
  ASSERT_FALSE(j.empty());
  EXPECT_EQ(j["lm_noise"], "aware");
  EXPECT_EQ(j["noise_sigma_source"], "estimated");
  EXPECT_NEAR(j["noise_sigma"].get<double>(), 0.024, 0.024 * 0.15);
  EXPECT_LT(vertical_error(j, csv), vertical_error(fit_lm(csv, {"--plain-lm"}), csv));
  // --plain-lm is --lm-noise off: giving both is a usage error.
  const magcal_test::Run r =
      run_magcal({"fit", "--method", "lm", "--plain-lm", "--lm-noise", "aware", csv});
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST(MagcalLmNoise, NoAccelerometerTermMeansNoCorrection) {
  const std::string csv = vehicle("env90_off", "90", "1");
  EXPECT_EQ(fit_lm(csv, {"--no-accel"})["lm_noise"], "off");
}

TEST(MagcalLmNoise, ADescentThatDoesNotConvergeIsExitThreeSayingWhy) {
  // Yaw-only (±2° wobble) at the paper's noise with all nine genes: the vertical genes are not
  // determined and the corrected descents wander (bench/limited_rotation, yaw-only row). On
  // these seeds each variant ends on its iteration limit (measured; the plain fit converges and
  // the coverage gate refuses it, exit 4).
  for (const auto& [seed, variant, name] :
       {std::tuple{"2", "weighted", "noise-weighted"}, std::tuple{"1", "aware", "noise-aware"}}) {
    const std::string csv = vehicle(std::string("yaw_") + variant, "2", seed);
    const magcal_test::Run r = run_magcal(
        {"fit", "--method", "lm", "--model", "full", "--lm-noise", variant, csv});
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find(csv + ": method lm: the " + name + " fit did not converge in "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--model auto or yaw"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--plain-lm"), std::string::npos) << r.err;
    EXPECT_EQ(run_magcal({"fit", "--method", "lm", "--model", "full", "--plain-lm", csv}).code, 4);
  }
}

}  // namespace
