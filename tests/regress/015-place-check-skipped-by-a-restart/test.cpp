// Found in review of the World Magnetic Model check: the daemon checked a calibration against
// the place only where it followed the run to its end. A run that ended on the daemon's side
// first (here ahrsd killed during it: the next start ends it "interrupted") while the board went
// on and finished it was never checked, yet verify found it IDENTICAL and store took it: a run
// the technician asked to be checked at 0,120 (where the emulator's field is not) was stored.
// The place is now recorded at the start, and store refuses a run asked to be checked that was
// not found plausible.
#include <gtest/gtest.h>
#include <signal.h>

#include "regress_daemon.hpp"

namespace daemon_test {
namespace {

TEST(Regress015, ARunAskedToBeCheckedAtAPlaceThatEndedBeforeTheCheckIsNotStored) {
  TempDir dir("r015");
  EmuOptions o;
  o.serial = "PLACE1";
  o.speed = 5;
  o.extra = {"--location", "52,0", "--date", "2026.0"};
  Emulator emu(dir, "board", o);
  auto d = std::make_unique<Daemon>(dir, std::vector<std::string>{emu.link()});
  auto cal = d->ctl_async({"--json", "calibrate", "--on-device", "--seed", "3", "--samples",
                           "1000", "--generations", "300", "--location", "0,120", "--date",
                           "2026.0"},
                          "cal");
  ASSERT_TRUE(wait_running_on_board(*d, 60));
  d->process().signal(SIGKILL);
  (void)d->process().wait(30);
  (void)Daemon::finish(*cal, 60);
  d.reset();
  d = std::make_unique<Daemon>(dir, std::vector<std::string>{emu.link()});
  // The board finishes the run and applies it; the host replay finds it IDENTICAL.
  ASSERT_TRUE(regress::eventually(120, [&] { return d->ctl({"verify"}).code == 0; }));
  const json runs = d->ctl({"--json", "runs"}).doc();
  ASSERT_EQ(runs["runs"].size(), 1u) << runs;
  EXPECT_EQ(runs["runs"][0]["status"], "interrupted") << runs;
  const CtlResult store = d->ctl({"store"});
  EXPECT_EQ(store.code, 8) << store.out << store.err;
  EXPECT_NE(store.err.find("was to be checked at 0,120 and was not (it ended interrupted before "
                           "the check): calibrate again"),
            std::string::npos)
      << store.err;
  EXPECT_EQ(d->ctl({"--json", "calibration"}).doc()["state"], "active");
}

}  // namespace
}  // namespace daemon_test
