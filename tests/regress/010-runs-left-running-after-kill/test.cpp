// Found while building the soak's audit (bench/soak): after kill -9 of ahrsd during an
// on-device run, the run stayed "running" in the index and in run.json for good, as if it
// were still going on; a restarted daemon never ended it. Now the next start ends every such
// run "interrupted" with its reason, in both places, and the board's finished run can still
// be verified.
#include <gtest/gtest.h>
#include <signal.h>

#include "regress_daemon.hpp"

namespace daemon_test {
namespace {

TEST(Regress010, ARunLeftRunningByAKilledDaemonEndsInterruptedAtTheNextStart) {
  TempDir dir("r010");
  EmuOptions o;
  o.serial = "KILL1";
  o.speed = 5;
  Emulator emu(dir, "board", o);
  auto d = std::make_unique<Daemon>(dir, std::vector<std::string>{emu.link()});
  auto cal = d->ctl_async({"--json", "calibrate", "--on-device", "--seed", "3", "--samples",
                           "1000", "--generations", "300"},
                          "cal");
  ASSERT_TRUE(wait_running_on_board(*d, 60));
  d->process().signal(SIGKILL);
  (void)d->process().wait(30);
  (void)Daemon::finish(*cal, 60);
  const std::string run_dir = d->data_dir() + "/boards/KILL1";
  const fs::path run = fs::directory_iterator(run_dir)->path();
  ASSERT_EQ(read_json(run / "run.json")["status"], "running") << "the kill left it so";
  d.reset();
  d = std::make_unique<Daemon>(dir, std::vector<std::string>{emu.link()});
  const json runs = d->ctl({"--json", "runs"}).doc();
  ASSERT_EQ(runs["runs"].size(), 1u) << runs;
  EXPECT_EQ(runs["runs"][0]["status"], "interrupted") << runs;
  EXPECT_NE(runs["runs"][0]["reason"].get<std::string>().find("ahrsd stopped during the run"),
            std::string::npos) << runs;
  EXPECT_FALSE(runs["runs"][0]["finished_utc"].is_null()) << runs;
  const json rj = read_json(run / "run.json");
  EXPECT_EQ(rj["status"], "interrupted") << rj;
  EXPECT_EQ(rj["run_id"], runs["runs"][0]["run_id"]) << rj;
  EXPECT_FALSE(rj["finished_utc"].is_null()) << rj;
  // The board went on and finished: the run can still be verified.
  ASSERT_TRUE(regress::eventually(120, [&] { return d->ctl({"verify"}).code == 0; }));
}

}  // namespace
}  // namespace daemon_test
