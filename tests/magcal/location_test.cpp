// magcal fit --location through the real binary: a vehicle recording simulated with WMM2025's
// field at a place gets that place's declination in its result and passes the plausibility gate
// there; the same recording claimed at another place, or in the wrong unit, is refused (exit 4,
// nothing on stdout); a date outside the model's validity is a usage error.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/wmm/wmm.hpp"
#include "run_magcal.hpp"

namespace {

using magcal_test::run_magcal;
using magcal_test::scratch;

const ahrs::wmm::Field& here() {
  static const ahrs::wmm::Field f = ahrs::wmm::Model::wmm2025().at({52.0, 0.0, 0.0}, 2026.0);
  return f;
}

// The paper's distortion (K = 0.2·I: the sensor measures 1.2× the field) on a vehicle within
// ±30°, in the given unit per nT.
std::string recording(const std::string& name, double per_nt) {
  const std::string path = (scratch() / name).string();
  const auto r = run_magcal({"simulate", "--preset", "paper", "--envelope", "30", "--seed", "3",
                             "--field-scale", std::to_string(here().f_nt * per_nt), "--unit", "uT",
                             "--inclination", std::to_string(here().inclination_deg), "--out",
                             path});
  EXPECT_EQ(r.code, 0) << r.err;
  return path;
}

TEST(MagcalLocation, DeclinationInTheResultAndThePlausibilityGatePasses) {
  const std::string csv = recording("here.csv", 1e-3);
  const auto r = run_magcal({"fit", "--method", "lm", "--location", "52,0", "--date", "2026.0", csv});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& l = j.at("location");
  EXPECT_EQ(l.at("model"), "WMM-2025");
  EXPECT_DOUBLE_EQ(l.at("declination_deg").get<double>(), here().declination_deg);
  EXPECT_DOUBLE_EQ(l.at("inclination_deg").get<double>(), here().inclination_deg);
  const auto& dip = l.at("dip_check");
  EXPECT_TRUE(dip.at("ok").get<bool>());
  EXPECT_LT(std::fabs(dip.at("difference_deg").get<double>()), 1.0) << dip;
  const auto& field = l.at("field_check");
  EXPECT_TRUE(field.at("ok").get<bool>());
  EXPECT_NEAR(field.at("measured_nt").get<double>() / here().f_nt, 1.2, 0.02) << field;

  // The strength check off for raw counts; the dip still checked.
  const auto n = run_magcal({"fit", "--method", "lm", "--location", "52,0", "--date", "2026.0",
                             "--input-unit", "none", csv});
  ASSERT_EQ(n.code, 0) << n.err;
  const auto ln = nlohmann::json::parse(n.out).at("location");
  EXPECT_FALSE(ln.at("field_check").at("checked").get<bool>());
  EXPECT_TRUE(ln.at("dip_check").at("checked").get<bool>());
}

TEST(MagcalLocation, AnotherPlaceOrUnitIsRefused) {
  const std::string csv = recording("here2.csv", 1e-3);
  // On the equator at 120° E the inclination is about -15° and the field 41 uT.
  const auto r = run_magcal({"fit", "--method", "lm", "--location", "0,120", "--date", "2026.0", csv});
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("plausibility against WMM-2025 at 0,120"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("inclination"), std::string::npos) << r.err;
  // The tolerance is the user's: wide enough, it passes.
  EXPECT_EQ(run_magcal({"fit", "--method", "lm", "--location", "0,120", "--date", "2026.0",
                        "--wmm-dip-tolerance", "90", "--wmm-field-tolerance", "100", csv})
                .code,
            0);

  // A recording in nT read as uT: a thousand times the field.
  const std::string nt = recording("nt.csv", 1.0);
  const auto u = run_magcal({"fit", "--method", "lm", "--location", "52,0", "--date", "2026.0", nt});
  EXPECT_EQ(u.code, 4) << u.err;
  EXPECT_NE(u.err.find("the measured field"), std::string::npos) << u.err;
  EXPECT_EQ(u.err.find("inclination"), std::string::npos) << u.err;
  EXPECT_EQ(run_magcal({"fit", "--method", "lm", "--location", "52,0", "--date", "2026.0",
                        "--input-unit", "nT", nt})
                .code,
            0);
}

TEST(MagcalLocation, BadLocationOrDateIsAUsageError) {
  const std::string csv = recording("here3.csv", 1e-3);
  const auto d = run_magcal({"fit", "--location", "52,0", "--date", "2031-06-01", csv});
  EXPECT_EQ(d.code, 2);
  EXPECT_NE(d.err.find("--location: date 2031.41"), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("outside WMM-2025's validity 2025 to 2030"), std::string::npos) << d.err;
  const auto l = run_magcal({"fit", "--location", "52", csv});
  EXPECT_EQ(l.code, 2);
  EXPECT_NE(l.err.find("expected LAT,LON[,HEIGHT]"), std::string::npos) << l.err;
  EXPECT_EQ(run_magcal({"fit", "--date", "2026.0", csv}).code, 2);  // --date needs --location
}

// RMS heading error of magcal's correction (corrected = D - K·D - bias) on the paper's board as
// `magcal simulate` makes it (D = F·(1.2·x + 0.5) per axis), at pitch and roll in {-3, 0, 3}°
// and every 10° of heading: the field at WMM's inclination turned into the board, distorted,
// corrected, and levelled again with the known attitude before its heading is taken.
double tilt_heading_rms(const nlohmann::json& j) {
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const double f = here().f_nt * 1e-3, inc = here().inclination_deg * kRad;
  double sum = 0.0;
  int n = 0;
  for (double pitch : {-3.0, 0.0, 3.0})
    for (double roll : {-3.0, 0.0, 3.0})
      for (int h = 0; h < 360; h += 10) {
        const double cp = std::cos(pitch * kRad), sp = std::sin(pitch * kRad);
        const double cr = std::cos(roll * kRad), sr = std::sin(roll * kRad);
        const double l[3] = {std::cos(inc) * std::cos(h * kRad), -std::cos(inc) * std::sin(h * kRad),
                             std::sin(inc)};
        // body = Rx(roll)ᵀ·Ry(pitch)ᵀ·level; level = Ry(pitch)·Rx(roll)·body.
        const double y1[3] = {cp * l[0] - sp * l[2], l[1], sp * l[0] + cp * l[2]};
        const double x[3] = {y1[0], cr * y1[1] + sr * y1[2], -sr * y1[1] + cr * y1[2]};
        double d[3], c[3];
        for (int a = 0; a < 3; ++a) d[a] = f * (1.2 * x[a] + 0.5);
        for (int a = 0; a < 3; ++a) {
          c[a] = d[a] - j.at("bias")[a].get<double>();
          for (int b = 0; b < 3; ++b) c[a] -= j.at("K")[a][b].get<double>() * d[b];
        }
        const double z1[3] = {c[0], cr * c[1] - sr * c[2], sr * c[1] + cr * c[2]};
        const double lv[3] = {cp * z1[0] + sp * z1[2], z1[1], -sp * z1[0] + cp * z1[2]};
        const double e = std::remainder(h - std::atan2(-lv[1], lv[0]) / kRad, 360.0);
        sum += e * e;
        ++n;
      }
  return std::sqrt(sum / n);
}

// A vehicle that can only yaw: with --location the vertical axis comes from the dip at WMM's
// inclination, fitted together with the horizontal genes, so the heading holds at a tilt the
// calibration never saw; without it the vertical genes are reported as null.
TEST(MagcalLocation, YawOnlyGetsItsVerticalAxisFromTheInclination) {
  const std::string path = (scratch() / "yaw.csv").string();
  ASSERT_EQ(run_magcal({"simulate", "--preset", "paper", "--envelope", "2", "--seed", "4",
                        "--field-scale", std::to_string(here().f_nt * 1e-3), "--unit", "uT",
                        "--inclination", std::to_string(here().inclination_deg), "--out", path})
                .code,
            0);
  const std::vector<std::string> fit{"fit", "--method", "lm", "--model", "yaw",
                                     "--residual-max", "0.1"};
  auto with = fit;
  with.insert(with.end(), {"--location", "52,0", "--date", "2026.0", path});
  auto without = fit;
  without.push_back(path);
  const auto r = run_magcal(with);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("model"), "yaw+vertical");
  EXPECT_EQ(j.at("vertical").at("fit").get<std::string>().rfind("joint", 0), 0u) << j["vertical"];
  EXPECT_LT(j.at("vertical").at("dip_rms_deg").get<double>(), 2.0);
  ASSERT_TRUE(j.at("bias")[2].is_number());
  // (k22 stays 0, so on level data Δx2 also carries the vertical scale: the vertical bias need
  // not be the paper's 0.5 F; the heading at tilt is what shows the vertical axis calibrated,
  // 0.19° here.)
  EXPECT_LT(tilt_heading_rms(j), 0.5) << j;
  const auto plain = run_magcal(without);
  ASSERT_EQ(plain.code, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_TRUE(p.at("bias")[2].is_null());
}

}  // namespace
