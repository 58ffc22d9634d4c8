// The two real recordings in ../shared/data (no ground truth): the corrected field magnitude
// against the raw one, and the stability of the result across seeds, through the real binary.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "run_magcal.hpp"

namespace {

using nlohmann::json;
using magcal_test::run_magcal;
namespace hostcal = ahrs::hostcal;

const std::string kQmc =
    (magcal_test::shared_data() / "qmc5883l-fullsphere" / "noisy_raw_data.csv").string();
const std::string kAccMag =
    (magcal_test::shared_data() / "accmag-fullsphere" / "acc_mag_log.csv").string();

// The board's gate limits refuse both recordings (measured: the QMC5883L's residual 0.061 >
// 0.05, the accmag logger's dip spread 2.4-2.95° > 2°, its accelerometer and magnetometer are
// not perfectly aligned); these tests judge the calibration itself, so they relax those two.
// The accmag recording has ax, ay, az; these tests are of the paper's magnitude fitness, so
// without the accelerometer term (with λ = 64 the GA's seeds spread 0.015 on it, not 0.01).
json fit(const std::string& file, const char* seed) {
  const magcal_test::Run r = run_magcal({"fit", "--seed", seed, "--residual-max", "0.1",
                                         "--dip-spread-max", "4", "--no-accel", file});
  EXPECT_EQ(r.code, 0) << r.err;
  return json::parse(r.out);
}

hostcal::Correction correction_of(const json& j) {
  hostcal::Correction c;
  for (int i = 0; i < 3; ++i) {
    c.bias[i] = j["bias"][i].get<double>();
    for (int k = 0; k < 3; ++k) c.K[i][k] = j["K"][i][k].get<double>();
  }
  return c;
}

struct Spread {
  double relative_sd;  // standard deviation / mean of the magnitudes
  double noise_floor;  // the same for white noise alone, from consecutive samples
};

// The magnitudes over every row of the recording, in recording order. White noise is estimated
// from consecutive differences (sd(m[i+1] - m[i]) / sqrt(2)): the sensor turns slowly against
// the sample rate, so a calibration error, which follows the orientation, barely changes between
// neighbours, while noise does fully.
Spread spread(const std::vector<double>& m) {
  double mean = 0, var = 0, dvar = 0;
  const double n = static_cast<double>(m.size());
  for (double v : m) mean += v / n;
  for (double v : m) var += (v - mean) * (v - mean) / n;
  for (std::size_t i = 1; i < m.size(); ++i) dvar += (m[i] - m[i - 1]) * (m[i] - m[i - 1]) / (n - 1);
  return {std::sqrt(var) / mean, std::sqrt(dvar / 2.0) / mean};
}

std::vector<double> magnitudes(const hostcal::Recording& r, const hostcal::Correction* c) {
  std::vector<double> m;
  for (const hostcal::Vec3d& d : r.mag) {
    const hostcal::Vec3d v = c ? hostcal::apply_correction(*c, d) : d;
    m.push_back(std::hypot(v[0], v[1], v[2]));
  }
  return m;
}

// Largest difference of any gene (normalised units) between the seeds' results. The
// normalisation is the same for every seed (a deterministic sphere fit), so genes compare.
double seed_spread(const std::vector<json>& fits) {
  double worst = 0.0;
  for (const json& a : fits) {
    EXPECT_EQ(a["normalisation"], fits[0]["normalisation"]);
    for (int g = 0; g < 9; ++g)
      worst = std::max(worst, std::fabs(a["solution"][g].get<double>() -
                                        fits[0]["solution"][g].get<double>()));
  }
  return worst;
}

TEST(MagcalRealData, AccMagFullSphere) {
  const hostcal::Recording rec = hostcal::read_csv(kAccMag);
  ASSERT_EQ(rec.mag.size(), 12000u);
  ASSERT_TRUE(rec.has_acc);
  std::vector<json> fits;
  for (const char* seed : {"1", "2", "3"}) fits.push_back(fit(kAccMag, seed));
  EXPECT_EQ(fits[0]["samples"], 4096);
  EXPECT_EQ(fits[0]["genes_at_bound"].size(), 0u);
  const hostcal::Correction c = correction_of(fits[0]);
  const Spread raw = spread(magnitudes(rec, nullptr)), cor = spread(magnitudes(rec, &c));
  EXPECT_LE(3.0 * cor.relative_sd, raw.relative_sd)
      << "raw " << raw.relative_sd << " corrected " << cor.relative_sd;
  EXPECT_LE(seed_spread(fits), 0.01);
}

TEST(MagcalRealData, Qmc5883lFullSphere) {
  // 22,743 raw counts after a 2-line preamble, the first 60 s lying still.
  const hostcal::Recording rec = hostcal::read_csv(kQmc);
  ASSERT_EQ(rec.header_line, 3u);
  ASSERT_EQ(rec.mag.size(), 22743u);
  std::vector<json> fits;
  for (const char* seed : {"1", "2", "3"}) fits.push_back(fit(kQmc, seed));
  EXPECT_EQ(fits[0]["input_samples"], 22743);
  EXPECT_EQ(fits[0]["normalisation"]["unit_per_count"], 1.0);
  // Its y axis needs a gain of about 1.6 (k11 = -0.63): within magcal's bound, not at it.
  EXPECT_EQ(fits[0]["genes_at_bound"].size(), 0u) << fits[0]["genes_at_bound"];
  const hostcal::Correction c = correction_of(fits[0]);
  const Spread raw = spread(magnitudes(rec, nullptr)), cor = spread(magnitudes(rec, &c));
  // This sensor's white noise is about 60 counts per axis, 5-6% of the field, while the raw
  // magnitude's relative spread is only 9% (its hard iron, ~7000 counts, is five times the
  // field): no correction can bring the spread 3x below the raw one. What a calibration can do
  // is remove everything but the noise: the corrected spread must be within 10% of the noise
  // floor (the sphere fit alone leaves 3.8 times the floor; the GA held at the core's default
  // gain bound 0.5 leaves 19% above it), and below the raw spread.
  EXPECT_LE(cor.relative_sd, 1.1 * cor.noise_floor)
      << "corrected " << cor.relative_sd << " noise floor " << cor.noise_floor;
  EXPECT_LT(cor.relative_sd, raw.relative_sd);
  // The noise, three times the paper's, and the flat misalignment directions it leaves (their
  // statistical standard error is 0.005-0.006 here) spread the GA's seeds up to ~0.03 on k21
  // with the paper preset: the 0.01 holds on accmag-fullsphere and the paper's data, not
  // on this recording (reported). Asserted: the seeds agree within 0.04.
  EXPECT_LE(seed_spread(fits), 0.04);
}

}  // namespace
