// Issue 9 through ahrsd and ahrsctl on ahrs-emu: a calibration the coverage gate refuses fails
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
  const CtlResult store = d.ctl({"store"});
  EXPECT_NE(store.code, 0) << store.out;

  // gene_mask 0: the board fits the yaw-only model it can determine, and verify replays it.
  const CtlResult red = d.ctl({"--json", "calibrate", "--on-device", "--seed", "3", "--samples",
                               "2048", "--generations", "1000", "--genes", "auto"});
  ASSERT_EQ(red.code, 0) << red.err;
  EXPECT_EQ(red.doc()["result"]["gene_mask"], 0x3b);
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.err << ver.out;
  EXPECT_TRUE(ver.doc()["identical"].get<bool>());
  EXPECT_EQ(ver.doc()["gene_mask"]["host"], 0x3b);
  const CtlResult human = d.ctl({"calibration"});
  EXPECT_EQ(human.code, 0);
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
