// The quality gates through ahrsd and ahrsctl on ahrs-emu: a calibration the coverage gate refuses fails
// with the plain sentence and leaves nothing to store; an on-device run with the accelerometer
// term and the reduced model chosen by coverage verifies bit-identical on the host.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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
