// The quality gates through ahrsd and ahrsctl on ahrs-emu: a calibration the coverage gate refuses fails
// with the plain sentence and leaves nothing to store; an on-device run with the accelerometer
// term and the reduced model chosen by coverage verifies bit-identical on the host; a place's
// field strength and inclination check the result.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "ahrs/wmm/wmm.hpp"
#include "harness.hpp"

using namespace daemon_test;

namespace {

EmuOptions vehicle(const std::string& serial, const std::string& envelope) {
  EmuOptions o;
  o.serial = serial;
  o.speed = 40;
  o.extra = {"--preset", "rouv", "--envelope", envelope, "--seed", "5"};
  return o;
}

}  // namespace

TEST(GatesE2E, TooLittleCoverageIsRefusedInPlainWordsAndNothingIsStored) {
  TempDir dir("gates-cov");
  Emulator emu(dir, "board", vehicle("EMU-GATE-1", "3"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl({"calibrate", "--on-device", "--seed", "3", "--samples", "2048",
                               "--generations", "1000", "--genes", "all"});
  EXPECT_NE(cal.code, 0);
  EXPECT_NE(cal.err.find("quality gate: the samples cover too little of the sphere"),
            std::string::npos)
      << cal.err;
  // Nothing was applied, so there is nothing to store: the daemon's own refusal (exit 8), and
  // the board shows no calibration and no slot written.
  const CtlResult store = d.ctl({"store"});
  EXPECT_EQ(store.code, 8) << store.out << store.err;
  EXPECT_NE(store.err.find("store refused: the board applies no calibration"), std::string::npos)
      << store.err;
  const CtlResult none = d.ctl({"--json", "calibration"});
  ASSERT_EQ(none.code, 0) << none.err;
  const json c = none.doc();
  EXPECT_EQ(c["state"], "none") << c.dump();
  for (const json& slot : c["slots"]) EXPECT_EQ(slot["state"], "empty") << c.dump();
  EXPECT_EQ(c["slots"].size(), 2u) << c.dump();

  // gene_mask 0: the board fits the yaw-only model it can determine, and verify replays it.
  const CtlResult red = d.ctl({"--json", "calibrate", "--on-device", "--seed", "3", "--samples",
                               "2048", "--generations", "1000", "--genes", "auto"});
  ASSERT_EQ(red.code, 0) << red.err;
  EXPECT_EQ(red.doc()["result"]["gene_mask"], 0x3b);
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.err << ver.out;
  EXPECT_TRUE(ver.doc()["identical"].get<bool>());
  EXPECT_EQ(ver.doc()["gene_mask"]["host"], 0x3b);
  // What is applied now is the reduced model of the verified run, not yet stored.
  const CtlResult after = d.ctl({"--json", "calibration"});
  ASSERT_EQ(after.code, 0) << after.err;
  EXPECT_EQ(after.doc()["state"], "active") << after.doc().dump();
  EXPECT_EQ(after.doc()["params"]["gene_mask"], 0x3b) << after.doc().dump();
}

TEST(GatesE2E, AccelerometerTermOnTheDeviceVerifiesBitIdentical) {
  TempDir dir("gates-acc");
  Emulator emu(dir, "board", vehicle("EMU-GATE-2", "30"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl({"calibrate", "--on-device", "--seed", "4", "--generations", "1500",
                               "--accelerometer", "4", "--genes", "auto"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  EXPECT_NE(cal.out.find("all nine"), std::string::npos) << cal.out;
  EXPECT_NE(cal.out.find("accelerometer"), std::string::npos) << cal.out;
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.err << ver.out;
  const json v = ver.doc();
  EXPECT_TRUE(v["identical"].get<bool>());
  EXPECT_TRUE(v["accelerometer_term"]["used"].get<bool>());
  EXPECT_EQ(v["gene_mask"]["board"], 0x1ff);
}

// calibrate --location: the daemon checks the field the sensor measures and the dip the
// accelerometer sees through the calibration against the World Magnetic Model at the place. The
// emulator simulates the field at 52 N 0 E; told the board is on the equator at 120 E, where the
// field is weaker and the inclination some 80 deg less, both are refused by name (exit 7, the run
// "implausible"), and the dip alone with the field's tolerance opened wide. Such a run verifies
// IDENTICAL (the board computed what it reports) but cannot be stored.
// A board that can only yaw (the emulator's manoeuvre within ±2° of level) at a known place: with
// the reduced model, calibrate sends cal_start_vertical, the board fits the vertical axis from the
// dip at the World Magnetic Model's inclination, and verify replays it bit for bit. Without the
// place, the same run leaves the vertical axis, and the dip, degrees off.
TEST(GatesE2E, AYawOnlyBoardAtAKnownPlaceGetsItsVerticalAxisFromTheDip) {
  TempDir dir("gates-vertical");
  EmuOptions o;
  o.serial = "EMU-GATE-5";
  o.speed = 40;
  o.extra = {"--location", "52,0", "--date", "2026.0", "--envelope", "2"};
  Emulator emu(dir, "board", o);
  Daemon d(dir, {emu.link()});
  const double inclination =
      ahrs::wmm::Model::wmm2025().at(ahrs::wmm::parse_location("52,0"), 2026.0).inclination_deg;
  const std::vector<std::string> cal{"--json", "calibrate", "--on-device", "--seed", "8",
                                     "--genes", "yaw"};
  std::vector<std::string> here = cal;
  for (const char* a : {"--date", "2026.0", "--location", "52,0"}) here.push_back(a);
  const CtlResult r = d.ctl(here);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json res = r.doc()["result"];
  EXPECT_EQ(res["gene_mask"], 0x00ff) << res;  // PROTOCOL.md: the reduced model and Δx2, k20, k21
  EXPECT_NEAR(res["physical"]["dip_deg"].get<double>(), inclination, 0.5) << res["physical"];
  EXPECT_EQ(res["location"]["plausible"], true) << res["location"];
  const json settings =
      json::parse(read_file(r.doc()["record"].get<std::string>() + "/settings.json"));
  EXPECT_EQ(settings["vertical"]["request"], "cal_start_vertical") << settings;
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.out << ver.err;
  EXPECT_EQ(ver.doc()["identical"], true) << ver.out;
  EXPECT_GT(ver.doc()["replay"]["vertical"]["passes"].get<int>(), 1) << ver.out;
  // The board does not report the inclination back: without the record, no replay can be right.
  json without = settings;
  without.erase("vertical");
  {
    std::ofstream(r.doc()["record"].get<std::string>() + "/settings.json") << without.dump();
  }
  const CtlResult blind = d.ctl({"--json", "verify"});
  EXPECT_NE(blind.code, 0) << blind.out;
  EXPECT_NE(blind.err.find("from an inclination this daemon has no record of"), std::string::npos)
      << blind.err;

  const CtlResult plain = d.ctl(cal);
  ASSERT_EQ(plain.code, 0) << plain.out << plain.err;
  const json pres = plain.doc()["result"];
  EXPECT_EQ(pres["gene_mask"], 0x003b) << pres;  // the reduced model alone
  const json pdip = pres["board_result"]["dip_deg"];
  EXPECT_GT(std::fabs(pdip.get<double>() - inclination), 2.0) << pres["board_result"];
}

TEST(GatesE2E, TheLocationChecksTheFieldAndTheDipAgainstTheWorldMagneticModel) {
  TempDir dir("gates-wmm");
  EmuOptions o;
  o.serial = "EMU-GATE-3";
  o.speed = 40;
  o.extra = {"--location", "52,0", "--date", "2026.0"};
  Emulator emu(dir, "board", o);
  Daemon d(dir, {emu.link()});
  const double inclination =
      ahrs::wmm::Model::wmm2025().at(ahrs::wmm::parse_location("52,0"), 2026.0).inclination_deg;
  const std::vector<std::string> cal{"--json", "calibrate", "--on-device", "--seed", "6",
                                     "--samples", "1000", "--generations", "300", "--date",
                                     "2026.0", "--location"};
  auto at = [&](const std::string& place, const std::vector<std::string>& more = {}) {
    std::vector<std::string> a = cal;
    a.push_back(place);
    a.insert(a.end(), more.begin(), more.end());
    return d.ctl(a);
  };
  const CtlResult here = at("52,0");
  ASSERT_EQ(here.code, 0) << here.out << here.err;
  const json res = here.doc()["result"];
  const double dip = res["physical"]["dip_deg"].get<double>();
  EXPECT_NEAR(dip, inclination, 0.5) << res["physical"];
  // The host's figure from the downloaded dataset agrees with the board's (which averages the
  // angles, where the host takes the angle of the mean sine).
  EXPECT_NEAR(dip, res["board_result"]["dip_deg"].get<double>(), 0.05) << res["board_result"];
  EXPECT_EQ(res["location"]["plausible"], true) << res["location"];
  EXPECT_EQ(res["location"]["dip"]["ok"], true) << res["location"];
  EXPECT_NE(here.err.find("location: accelerometer dip"), std::string::npos) << here.err;
  EXPECT_NE(here.err.find("): plausible"), std::string::npos) << here.err;

  const CtlResult there = at("0,120");
  EXPECT_EQ(there.code, 7) << there.out << there.err;
  EXPECT_NE(there.err.find("not plausible at 0,120: the measured field"), std::string::npos)
      << there.err;
  EXPECT_NE(there.err.find("; the accelerometer's dip"), std::string::npos) << there.err;
  const json runs = d.ctl({"--json", "runs"}).doc()["runs"];
  ASSERT_GE(runs.size(), 2u) << runs;
  EXPECT_EQ(runs[0]["status"], "implausible") << runs[0];
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.out << ver.err;
  EXPECT_EQ(ver.doc()["run_id"], runs[0]["run_id"]) << ver.out;
  const CtlResult store = d.ctl({"store"});
  EXPECT_EQ(store.code, 8) << store.out << store.err;
  EXPECT_NE(store.err.find("was found implausible: the calibration is not plausible at 0,120"),
            std::string::npos) << store.err;

  const CtlResult dip_only = at("0,120", {"--wmm-field-tolerance", "100"});
  EXPECT_EQ(dip_only.code, 7) << dip_only.out << dip_only.err;
  EXPECT_NE(dip_only.err.find("not plausible at 0,120: the accelerometer's dip"), std::string::npos)
      << dip_only.err;
  // On the host an implausible fit never reaches the board: it still applies the on-device run.
  const json before = d.ctl({"--json", "calibration"}).doc();
  const CtlResult host = d.ctl({"--json", "calibrate", "--host", "--method", "lm", "--samples",
                                "1500", "--date", "2026.0", "--location", "0,120"});
  EXPECT_EQ(host.code, 7) << host.out << host.err;
  EXPECT_NE(host.err.find("nothing was uploaded"), std::string::npos) << host.err;
  EXPECT_EQ(d.ctl({"--json", "runs"}).doc()["runs"][0]["status"], "implausible");
  const json after = d.ctl({"--json", "calibration"}).doc();
  EXPECT_EQ(after["params"], before["params"]) << after;
  // A tolerance without a place is refused, not ignored: by ahrsctl, and by the daemon itself,
  // which also names a bad place and a date that is not a string, before any run begins.
  const CtlResult lone = d.ctl({"calibrate", "--on-device", "--wmm-dip-tolerance", "2"});
  EXPECT_EQ(lone.code, 2) << lone.out << lone.err;
  const size_t runs_before = d.ctl({"--json", "runs"}).doc()["runs"].size();
  RawSocket raw(d.socket());
  auto refusal = [&](const std::string& params) {
    raw.send("{\"id\": 1, \"cmd\": \"calibrate\", " + params + "}\n");
    const json r = raw.reply();
    EXPECT_EQ(r["error"]["code"], "bad_parameter") << r;
    return r["error"]["message"].get<std::string>();
  };
  EXPECT_EQ(refusal("\"wmm_dip_tolerance\": 2"), "calibrate: wmm_dip_tolerance needs location");
  EXPECT_EQ(refusal("\"location\": \"95,0\"").rfind("calibrate: location 95,0, date today: ", 0), 0u);
  EXPECT_NE(refusal("\"location\": \"52,0\", \"date\": 2026.5").find("date"), std::string::npos);
  EXPECT_EQ(d.ctl({"--json", "runs"}).doc()["runs"].size(), runs_before);
}
