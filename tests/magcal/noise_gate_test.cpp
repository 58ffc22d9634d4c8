// The residual and dip-spread gates judged against the sensor's own noise: the core's noise
// estimator from consecutive samples, both real recordings passing with the default gates, a
// genuinely bad calibration still refused (in terms of that noise), and --model auto choosing the
// reduced model when the full one is not determined.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ahrs/core/pcg32.hpp"
#include "ahrs/core/quality.hpp"
#include "run_magcal.hpp"

namespace {

using nlohmann::json;
using magcal_test::run_magcal;

const std::string kQmc =
    (magcal_test::shared_data() / "qmc5883l-fullsphere" / "noisy_raw_data.csv").string();
const std::string kAccMag =
    (magcal_test::shared_data() / "accmag-fullsphere" / "acc_mag_log.csv").string();

// Box-Muller on the core's PCG32 (deterministic).
std::vector<float> white(uint32_t n, float sigma, uint64_t seed) {
  ahrs::core::Pcg32 rng(seed, 54);
  std::vector<float> v;
  while (v.size() < n) {
    const double u1 = (rng.next() + 1.0) / 4294967297.0, u2 = rng.next() / 4294967296.0;
    v.push_back(static_cast<float>(sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * M_PI * u2)));
  }
  return v;
}

TEST(SampleNoise, WhiteNoiseUnderASmoothSignalIsMeasuredAndJerksDoNotCount) {
  const uint32_t n = 4096;
  const std::vector<float> e = white(n, 0.02f, 7);
  // A slow orientation-dependent error (what a calibration error looks like) plus the noise.
  auto signal = [&](uint32_t i) { return 0.3f * std::sin(static_cast<float>(i) * 0.01f) + e[i]; };
  const float s = ahrs::core::sample_noise(n, [&](uint32_t i, float& v) {
    v = signal(i);
    return true;
  });
  EXPECT_NEAR(s, 0.02f, 0.001f);  // the smooth part is not noise
  // Twenty jumps of 1 (the board jerked): left out by the second pass.
  const float j = ahrs::core::sample_noise(n, [&](uint32_t i, float& v) {
    v = signal(i) + (i % 200 == 0 ? 1.0f : 0.0f);
    return true;
  });
  EXPECT_NEAR(j, 0.02f, 0.002f);
  // Samples without the quantity break the runs; every third missing leaves no run of three.
  EXPECT_EQ(ahrs::core::sample_noise(n, [&](uint32_t i, float& v) {
              v = signal(i);
              return i % 3 != 0;
            }),
            0.0f);
}

json fit(const std::vector<std::string>& args, int expect) {
  const magcal_test::Run r = run_magcal(args);
  EXPECT_EQ(r.code, expect) << r.err;
  return r.code == 0 ? json::parse(r.out) : json::object();
}

TEST(NoiseGates, BothRealRecordingsPassTheDefaultGates) {
  // Measured with the fixed 5 % and 2° alone: the QMC5883L's residual 0.061 and the accmag
  // logger's dip spread 2.7° were refused; each is within 1.5 times its noise.
  for (const char* method : {"ga", "lm"}) {
    const json q = fit({"fit", "--method", method, kQmc}, 0)["quality"];
    if (q.is_null()) continue;
    EXPECT_GT(q["rms"].get<double>(), 0.05) << method;  // above the fixed limit...
    EXPECT_LE(q["rms"].get<double>(), 1.5 * q["rms_noise"].get<double>()) << method;
    EXPECT_FLOAT_EQ(q["residual_limit"].get<float>(), 1.5f * q["rms_noise"].get<float>())
        << method;
    const json a = fit({"fit", "--method", method, kAccMag}, 0)["quality"];
    if (a.is_null()) continue;
    EXPECT_GT(a["dip_spread_deg"].get<double>(), 2.0) << method;
    EXPECT_LE(a["dip_spread_deg"].get<double>(), a["dip_spread_limit_deg"].get<double>());
  }
  // The fixed limits alone still refuse them (so the above is the noise rule at work).
  fit({"fit", "--noise-factor", "0", kQmc}, 4);
  fit({"fit", "--noise-factor", "0", kAccMag}, 4);
}

TEST(NoiseGates, ABadCalibrationOfTheSameSensorIsRefusedInTermsOfItsNoise) {
  // The QMC5883L needs a y gain of 1.6 (k11 = -0.63); held to |k_ii| <= 0.2 the GA leaves an
  // error that follows the orientation, several times the noise.
  const magcal_test::Run r = run_magcal({"fit", "--gain-bound", "0.2", kQmc});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("quality gate residual: the fit residual is above what the sensor's own "
                       "noise explains (rms "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("times the noise of consecutive samples"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("error that follows the orientation"), std::string::npos) << r.err;
}

TEST(NoiseGates, AutoChoosesTheReducedModelWhenTheFullOneIsNotDetermined) {
  // A vehicle that wobbles ±5° at most, with the accelerometer: the coverage estimate before the
  // fit passes the full model, whose fit then degenerates (exit 3 before); auto must fit yaw.
  const std::string csv = (magcal_test::scratch() / "wobble5.csv").string();
  ASSERT_EQ(run_magcal({"simulate", "--preset", "paper", "--envelope", "5", "--seed", "3",
                        "--out", csv}).code, 0);
  EXPECT_EQ(run_magcal({"fit", "--method", "lm", "--model", "full", csv}).code, 3);
  for (const char* method : {"lm", "ga"}) {
    const json j = fit({"fit", "--method", method, "--model", "auto", csv}, 0);
    if (j.empty()) continue;
    EXPECT_EQ(j["model"], "yaw") << method;
    EXPECT_NE(j["model_choice"].get<std::string>().find("not determined"), std::string::npos)
        << j["model_choice"];
  }
  // Data that determine all nine keep the full model, and say so.
  const std::string rov = (magcal_test::scratch() / "env30.csv").string();
  ASSERT_EQ(run_magcal({"simulate", "--envelope", "30", "--seed", "3", "--out", rov}).code, 0);
  const json f = fit({"fit", "--method", "lm", "--model", "auto", rov}, 0);
  EXPECT_EQ(f["model"], "full");
  EXPECT_EQ(f["model_choice"], "full: the coverage determines all nine genes");
}

}  // namespace
