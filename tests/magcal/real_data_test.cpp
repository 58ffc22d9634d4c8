// The two real recordings in ../shared/data (no ground truth): the corrected field magnitude
// against the raw one, and the stability of the result across seeds, through the real binary;
// and a tilt-limited part of the accmag recording against the fit of its full sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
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

// Both recordings pass the board's gates by default (noise_gate_test.cpp); these tests judge the
// calibration itself across seeds, whose residual and dip spread vary about those limits (the
// QMC5883L's residual 0.061, the accmag logger's dip spread 2.4-2.95°), so they relax those two.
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

// Heading RMS (degrees) between two corrections over the recording's rows, tilt-compensated
// with each row's accelerometer: the angle between the horizontal parts of the corrected fields.
double heading_rms(const hostcal::Recording& r, const hostcal::Correction& a,
                   const hostcal::Correction& b) {
  double s = 0;
  for (std::size_t i = 0; i < r.mag.size(); ++i) {
    const hostcal::Vec3d& g = r.acc[i];
    const double gn = std::hypot(g[0], g[1], g[2]);
    const hostcal::Vec3d d{g[0] / gn, g[1] / gn, g[2] / gn};
    hostcal::Vec3d h[2];
    for (int k = 0; k < 2; ++k) {
      const hostcal::Vec3d m = hostcal::apply_correction(k == 0 ? a : b, r.mag[i]);
      const double p = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
      for (int j = 0; j < 3; ++j) h[k][j] = m[j] - p * d[j];
    }
    const hostcal::Vec3d x{h[0][1] * h[1][2] - h[0][2] * h[1][1],
                           h[0][2] * h[1][0] - h[0][0] * h[1][2],
                           h[0][0] * h[1][1] - h[0][1] * h[1][0]};
    const double ang = std::atan2(x[0] * d[0] + x[1] * d[1] + x[2] * d[2],
                                  h[0][0] * h[1][0] + h[0][1] * h[1][1] + h[0][2] * h[1][2]);
    s += ang * ang;
  }
  return std::sqrt(s / static_cast<double>(r.mag.size())) * 180.0 / M_PI;
}

// A real limited rotation: the accmag rows tilted at most 30° from z down (2812 of 12000),
// calibrated alone, against the plain lm on the whole (full-sphere) recording. The noise-weighted
// lm, magcal's default with the accelerometer, must point clearly closer to the reference than
// the plain lm. Measured: 0.99° against 3.44°. The noise-aware variant does not converge on this
// subset: its σ̂ (about 0.024) is about three times the white noise of consecutive samples
// (0.007-0.009 per axis), so the residual is mostly unmodelled error (accelerometer and
// magnetometer misaligned, README of the data) and a σ² correction over-corrects.
TEST(MagcalRealData, AccMagTiltedAtMost30DegreesAgainstTheFullSphere) {
  const hostcal::Recording all = hostcal::read_csv(kAccMag);
  ASSERT_TRUE(all.has_acc);
  const std::string sub = (magcal_test::scratch() / "accmag_tilt30.csv").string();
  {
    std::ofstream out(sub);
    out << "ax,ay,az,mx,my,mz\n";
    out.precision(17);
    for (std::size_t i = 0; i < all.mag.size(); ++i) {
      const hostcal::Vec3d& a = all.acc[i];
      if (-a[2] / std::hypot(a[0], a[1], a[2]) < std::cos(30.0 * M_PI / 180.0)) continue;
      out << a[0] << ',' << a[1] << ',' << a[2] << ',' << all.mag[i][0] << ','
          << all.mag[i][1] << ',' << all.mag[i][2] << '\n';
    }
  }
  const hostcal::Recording tilted = hostcal::read_csv(sub);
  ASSERT_EQ(tilted.mag.size(), 2812u);
  auto lm = [](const std::string& file, std::vector<std::string> extra) {
    std::vector<std::string> args{"fit", "--method", "lm", "--residual-max", "0.1",
                                  "--dip-spread-max", "4"};
    args.insert(args.end(), extra.begin(), extra.end());
    args.push_back(file);
    return run_magcal(args);
  };
  const magcal_test::Run ref = lm(kAccMag, {"--plain-lm"}), plain = lm(sub, {"--plain-lm"}),
                         weighted = lm(sub, {}), aware = lm(sub, {"--lm-noise", "aware"});
  ASSERT_EQ(ref.code, 0) << ref.err;
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(weighted.code, 0) << weighted.err;
  const json w = json::parse(weighted.out);
  EXPECT_EQ(w["lm_noise"], "weighted");
  const hostcal::Correction c_ref = correction_of(json::parse(ref.out));
  const double e_plain = heading_rms(tilted, c_ref, correction_of(json::parse(plain.out)));
  const double e_weighted = heading_rms(tilted, c_ref, correction_of(w));
  // The sensor's white noise per axis, from consecutive samples of the reference-corrected
  // field (whose magnitude is about 1, as σ̂'s normalised units): sd of the difference / √2.
  double white[3] = {0, 0, 0};
  for (int j = 0; j < 3; ++j) {
    double s2 = 0;
    for (std::size_t i = 1; i < all.mag.size(); ++i) {
      const double dv = hostcal::apply_correction(c_ref, all.mag[i])[j] -
                        hostcal::apply_correction(c_ref, all.mag[i - 1])[j];
      s2 += dv * dv;
    }
    white[j] = std::sqrt(s2 / static_cast<double>(all.mag.size() - 1) / 2.0);
  }
  std::printf("accmag white noise per axis %.4f %.4f %.4f\n", white[0], white[1], white[2]);
  std::printf("accmag tilt <= 30 deg against the full sphere: heading RMS plain %.3f deg, "
              "noise-weighted %.3f deg (sigma %.4f); noise-aware: %s\n",
              e_plain, e_weighted, w["noise_sigma"].get<double>(),
              aware.code == 0 ? "converged" : aware.err.c_str());
  EXPECT_LT(e_weighted, 1.5);
  EXPECT_LT(e_weighted, 0.5 * e_plain);
}

}  // namespace
