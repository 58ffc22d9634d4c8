// With flips and drops at 1e-2 per byte, 0 of 3 calibrations and 0 of 3 verifications
// completed: the fixed 4 attempts of 200 ms judged the board offline after the first unlucky
// request (a 20-sample dataset chunk is lost most of the time at that rate), and from then on
// every command failed at once with "board ... is offline". The link now measures its loss and
// round trip and adapts the reply timeout, the attempts before offline and the dataset chunk;
// at 1e-2 a calibrate, verify and store complete (slowly), and the calibration read back is the
// verified one.
#include <gtest/gtest.h>

#include "harness.hpp"

namespace daemon_test {
namespace {

TEST(Regress011, CalibrateVerifyStoreCompleteAtOnePercentLossPerByte) {
  TempDir dir("r011");
  EmuOptions o;
  o.serial = "LOSSY1";
  o.speed = 20;
  o.fault = "flip=0.01,drop=0.01";
  Emulator emu(dir, "board", o);
  Daemon d(dir, {emu.link()});
  // 500 samples, one kept in two: 10 s of the manoeuvre, as the other small runs cover (5 s
  // covered too little of the sphere for the gate on some runs, the start point varies).
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", "7", "--samples",
                               "500", "--divider", "2", "--generations", "200"},
                              300);
  ASSERT_EQ(cal.code, 0) << cal.out << cal.err;
  const json c = cal.doc();
  const CtlResult ver = d.ctl({"--json", "verify"}, 300);
  ASSERT_EQ(ver.code, 0) << ver.out << ver.err;
  const json v = ver.doc();
  EXPECT_TRUE(v["identical"].get<bool>()) << v;
  EXPECT_EQ(v["run_id"], c["run_id"]);
  const CtlResult st = d.ctl({"--json", "store"}, 300);
  ASSERT_EQ(st.code, 0) << st.out << st.err;
  const CtlResult back = d.ctl({"--json", "calibration"}, 300);
  ASSERT_EQ(back.code, 0) << back.out << back.err;
  const json k = back.doc();
  EXPECT_EQ(k["state"], "stored") << k;
  EXPECT_EQ(k["params"]["genes"], c["result"]["solution"]) << k;
  EXPECT_EQ(k["params"]["dataset_id"], c["dataset_id"]) << k;
  // The faults were real, and the link measured them.
  const json l = d.ctl({"--json", "boards"}, 300).doc()["boards"][0]["link"];
  EXPECT_GT(l["retries"].get<int>(), 0) << l;
  EXPECT_GT(l["byte_loss"].get<double>(), 1e-3) << l;
}

}  // namespace
}  // namespace daemon_test
