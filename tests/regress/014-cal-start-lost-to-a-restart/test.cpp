// Found by the soak (bench/soak): a board that lost power while it took a cal_start, before its
// ack left, was asked again once back and started the run there; but the daemon kept the boot
// it had read before the start. At the first status check without an event for a second it
// called the run lost ("rebooted during run", exit 5) while the restarted board went on and
// applied it; when the events kept coming the run ended ok, but its record carried the old boot,
// so verify found no record of it and replayed it as an unknown run. The run's boot is now that
// of the board that acknowledged the start.
#include <gtest/gtest.h>

#include "regress_daemon.hpp"

namespace daemon_test {
namespace {

TEST(Regress014, ARunStartedAgainOnABoardThatRestartedAtCalStartIsFollowedThere) {
  TempDir dir("r014");
  EmuOptions o;
  o.serial = "START1";
  o.nv = dir / "nv";
  o.fault = "power-loss-cal-start=1";
  auto emu = std::make_unique<Emulator>(dir, "board", o);
  Daemon d(dir, {emu->link()});
  const auto boot_of = [&] { return d.ctl({"--json", "boards"}).doc()["boards"][0]["boot_id"]; };
  const json first_boot = boot_of();
  auto cal = d.ctl_async({"--json", "calibrate", "--on-device", "--seed", "5", "--samples",
                          "1000", "--generations", "300"},
                         "cal");
  ASSERT_EQ(emu->process().wait(60), 3) << "the board lost power at the start";
  o.fault.clear();
  emu = std::make_unique<Emulator>(dir, "board", o);  // power back, same NV

  const CtlResult r = Daemon::finish(*cal, 180);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json c = r.doc();
  const json second_boot = boot_of();
  ASSERT_NE(second_boot, first_boot);
  const json runs = d.ctl({"--json", "runs"}).doc();
  ASSERT_EQ(runs["runs"].size(), 1u) << runs;
  EXPECT_EQ(runs["runs"][0]["boot_id"], second_boot) << runs;

  const CtlResult v = d.ctl({"--json", "verify"});
  ASSERT_EQ(v.code, 0) << v.out << v.err;
  EXPECT_EQ(v.doc()["run_id"], c["run_id"]) << v.out;
  EXPECT_EQ(v.doc()["identical"], true) << v.out;
  const CtlResult st = d.ctl({"--json", "store"});
  EXPECT_EQ(st.code, 0) << st.out << st.err;
}

}  // namespace
}  // namespace daemon_test
