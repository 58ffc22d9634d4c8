// magcal fit --format through the real binary, on magcal simulate's data: the parameter files
// applied as the autopilots apply them agree with the JSON result's correction.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "ahrs/export/export.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "readers.hpp"
#include "run_magcal.hpp"

namespace {

using namespace export_test;
using magcal_test::run_magcal;
using magcal_test::scratch;
using magcal_test::slurp;

struct Fitted {
  std::string csv;
  ahrs::exportcal::Calibration json;  // K and bias as magcal's JSON prints them
};

// The paper's generator with a skewed soft iron (so the symmetric forms drop a visible
// rotation), scaled to a 50 µT field, fitted by lm (fast; the formats do not depend on the
// method).
const Fitted& fitted() {
  static const Fitted f = [] {
    Fitted r;
    r.csv = (scratch() / "sim.csv").string();
    const auto sim = run_magcal({"simulate", "--preset", "paper", "--seed", "3", "--samples",
                                 "2000", "--field-scale", "50", "--unit", "uT",
                                 "--K", "0.2,0.08,0.15,-0.05,0.06,0.1", "--out", r.csv});
    EXPECT_EQ(sim.code, 0) << sim.err;
    const auto fit = run_magcal({"fit", "--method", "lm", r.csv});
    EXPECT_EQ(fit.code, 0) << fit.err;
    r.json = ahrs::exportcal::calibration_from_json(nlohmann::json::parse(fit.out));
    return r;
  }();
  return f;
}

Vec3d correct(const ahrs::exportcal::Calibration& cal, const Vec3d& d) {
  Vec3d c{};
  for (int r = 0; r < 3; ++r) {
    c[r] = d[r] - cal.bias[r];
    for (int k = 0; k < 3; ++k) c[r] -= cal.K[r][k] * d[k];
  }
  return c;
}

double norm(const Vec3d& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// The export's field against R_seen·(the JSON's correction), with R_seen the rotation between
// them in the data (which must be what the file prints) and one scale: agree to 1e-6.
void expect_file_matches_json(const std::string& format) {
  const Fitted& f = fitted();
  const std::string out = (scratch() / ("cal." + format)).string();
  const auto run = run_magcal({"fit", "--method", "lm", "--format", format, "--units", "uT",
                               "--out", out, f.csv});
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("drops a rotation of"), std::string::npos) << run.err;
  const std::string text = slurp(out);
  const auto p = format == "ardupilot" ? read_parm(text) : read_qgc(text);
  const auto rec = ahrs::hostcal::read_csv(f.csv);
  std::vector<Vec3d> exported, original;
  for (const Vec3d& d : rec.mag) {
    const Vec3d dg{d[0] * 0.01, d[1] * 0.01, d[2] * 0.01};  // µT to gauss
    exported.push_back(format == "ardupilot" ? apply_ardupilot(p, dg) : apply_px4(p, dg));
    original.push_back(correct(f.json, d));
  }
  const double scale = norm(exported[0]) / norm(original[0]);
  for (Vec3d& e : exported)
    for (double& x : e) x /= scale;
  const Mat3d r = best_rotation(exported, original);
  double worst = 0.0;
  for (std::size_t i = 0; i < exported.size(); ++i) {
    Vec3d re{};
    for (int k = 0; k < 3; ++k)
      re[k] = r[k][0] * exported[i][0] + r[k][1] * exported[i][1] + r[k][2] * exported[i][2];
    worst = std::max(worst, norm({re[0] - original[i][0], re[1] - original[i][1],
                                  re[2] - original[i][2]}));
  }
  EXPECT_LT(worst, 1e-6) << format;
  EXPECT_GT(rotation_angle_deg(r), 1.0);  // not the trivial case
  EXPECT_NEAR(printed_rotation_deg(text), rotation_angle_deg(r), 1e-4) << text;
}

TEST(MagcalExport, ArduPilotParm) { expect_file_matches_json("ardupilot"); }
TEST(MagcalExport, Px4Params) { expect_file_matches_json("px4"); }

TEST(MagcalExport, CHeaderIsTheJsonCorrection) {
  const Fitted& f = fitted();
  const auto run = run_magcal({"fit", "--method", "lm", "--format", "c", f.csv});
  ASSERT_EQ(run.code, 0) << run.err;
  const std::vector<double> consts = read_c_floats(run.out);
  double worst = 0.0;
  for (const Vec3d& d : ahrs::hostcal::read_csv(f.csv).mag) {
    const Vec3d a = apply_c(consts, d), b = correct(f.json, d);
    worst = std::max(worst, norm({a[0] - b[0], a[1] - b[1], a[2] - b[2]}));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(MagcalExport, AutopilotFormatWithoutUnitsIsAClearError) {
  const auto run = run_magcal({"fit", "--method", "lm", "--format", "px4", fitted().csv});
  EXPECT_EQ(run.code, 1);
  EXPECT_NE(run.err.find("--format px4 needs the physical unit"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("give --units"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty());
}

TEST(MagcalExport, JsonFormatIsTodaysResult) {
  const auto plain = run_magcal({"fit", "--method", "lm", fitted().csv});
  const auto json = run_magcal({"fit", "--method", "lm", "--format", "json", fitted().csv});
  ASSERT_EQ(json.code, 0) << json.err;
  auto a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(json.out);
  a.erase("elapsed_ms");
  b.erase("elapsed_ms");
  EXPECT_EQ(a, b);
}

}  // namespace
