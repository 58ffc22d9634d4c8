// A board that answers late once in a while is not offline. With the link's timeout adapted to
// the measured round trip (about a millisecond to an idle emulator, so the 20 ms floor), five
// attempts were spent in about 150 ms: a reply held up for 300 ms, as a loaded host or a busy
// USB hub holds it, took the board offline ("no reply to ... after 5 attempts", seen in
// scripts/demo while other suites ran), and the command in flight failed. The link now gives a
// request the clean link's whole budget (4 × 200 ms) before it judges the board offline.
#include <gtest/gtest.h>

#include "harness.hpp"

namespace daemon_test {
namespace {

TEST(Regress012, RepliesHeldUpFor300MsDoNotTakeTheBoardOffline) {
  TempDir dir("r012");
  EmuOptions o;
  o.serial = "STALL1";
  // About one byte in 200 the board's output stalls for 300 ms: every few replies one is late.
  o.fault = "delay=0.005:300ms";
  Emulator emu(dir, "board", o);
  Daemon d(dir, {emu.link()});
  int late = 0;
  for (int i = 0; i < 30; ++i) {
    const CtlResult ping = d.ctl({"--json", "ping"}, 60);
    ASSERT_EQ(ping.code, 0) << "ping " << i << ": " << ping.out << ping.err;
    if (ping.doc()["rtt_ms"].get<double>() > 250.0) ++late;
  }
  const json l = d.ctl({"--json", "boards"}, 60).doc()["boards"][0]["link"];
  EXPECT_EQ(l["went_offline"].get<int>(), 0) << l;
  // The stalls were real: some replies came after more than the adapted timeout.
  EXPECT_GT(late, 0) << l;
}

}  // namespace
}  // namespace daemon_test
