// Every CSV the product writes of samples, read back by `magcal fit` as it stands: the daemon's
// recorded dataset.csv, `ahrsctl stream --out` with and without --raw, and `magcal simulate`.
// The real ahrs-emu, ahrsd and ahrsctl (tests/daemon's harness) and the real magcal binary.
// (swing.csv is a table of headings, not samples: magcal has nothing to fit in it.)
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness.hpp"
#include "run_magcal.hpp"

namespace {

using daemon_test::CtlResult;
using daemon_test::Daemon;
using daemon_test::Emulator;
using daemon_test::EmuOptions;
using daemon_test::TempDir;
using nlohmann::json;
using magcal_test::run_magcal;

// magcal fit on a file: exit 0, the gates passed, and the result in the file's declared unit.
json fit_ok(const std::string& file, const std::vector<std::string>& more = {}) {
  std::vector<std::string> args{"fit", "--method", "lm"};
  args.insert(args.end(), more.begin(), more.end());
  args.push_back(file);
  const magcal_test::Run r = run_magcal(args);
  EXPECT_EQ(r.code, 0) << file << ": " << r.err;
  if (r.code != 0) return json::object();
  json j = json::parse(r.out);
  EXPECT_TRUE(j["quality"]["ok"].get<bool>()) << file;
  return j;
}

TEST(MagcalReadsWhatTheProductWrites, DaemonDatasetAndBothStreamFormats) {
  TempDir dir("mcrt");
  EmuOptions eo;
  eo.serial = "EMU-RT";
  Emulator emu(dir, "board", eo);
  Daemon d(dir, {emu.link()});
  const std::string raw = dir / "raw.csv", units = dir / "units.csv";
  // 4000 samples at 100 Hz: 40 s of the emulator's tumbling manoeuvre, every field direction.
  CtlResult s = d.ctl({"stream", "--count", "4000", "--raw", "--out", raw});
  ASSERT_EQ(s.code, 0) << s.err;
  s = d.ctl({"stream", "--count", "4000", "--out", units});
  ASSERT_EQ(s.code, 0) << s.err;
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--samples", "1000",
                               "--generations", "300", "--seed", "3"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const std::string dataset = cal.doc()["record"].get<std::string>() + "/dataset.csv";

  // Each read in µT (the scale the file declares), with the accelerometer term on (it needs g),
  // and a corrected field of the Earth's strength: counts taken as µT would be ~10 times it.
  for (const std::string& f : {raw, units, dataset}) {
    const json j = fit_ok(f);
    if (j.empty()) continue;
    EXPECT_EQ(j["input_unit"], "uT") << f;
    EXPECT_TRUE(j["accel_term"].is_object()) << f << ": " << j["accel_term"];
    EXPECT_GT(j["quality"]["field_radius"].get<double>(), 20.0) << f;
    EXPECT_LT(j["quality"]["field_radius"].get<double>(), 80.0) << f;
  }
  // The raw and the unit stream of the same board give the same calibration, within what two
  // recordings of its noise differ by.
  const json a = fit_ok(raw), b = fit_ok(units);
  if (!a.empty() && !b.empty()) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(a["bias"][i].get<double>(), b["bias"][i].get<double>(), 1.0) << "bias " << i;
    }
  }
  // dataset.csv holds the board's 1000 samples exactly as counts of its scale.
  const json ds = fit_ok(dataset);
  if (!ds.empty()) {
    EXPECT_EQ(ds["samples"], 1000);
  }
}

TEST(MagcalReadsWhatTheProductWrites, SimulateWithAndWithoutAccelerometer) {
  const std::string plain = (magcal_test::scratch() / "sim_plain.csv").string();
  const std::string rov = (magcal_test::scratch() / "sim_rov.csv").string();
  ASSERT_EQ(run_magcal({"simulate", "--field-scale", "50", "--unit", "uT", "--out", plain}).code, 0);
  ASSERT_EQ(run_magcal({"simulate", "--envelope", "90", "--out", rov}).code, 0);
  const json p = fit_ok(plain);
  if (!p.empty()) {
    EXPECT_EQ(p["input_unit"], "uT");
  }
  const json r = fit_ok(rov);
  if (!r.empty()) {
    EXPECT_TRUE(r["accel_term"].is_object());
  }
}

}  // namespace
