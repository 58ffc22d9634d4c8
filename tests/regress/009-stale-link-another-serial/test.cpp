// After kill -9 of an emulator, its --link symlink led to a pty that a second emulator (another
// serial) received; ahrsd took the port over within a second, logged "the board rebooted" and
// board AAA1 silently became BBB2: the run in progress on AAA1 ended as a reboot of BBB2 and
// `boards` listed BBB2 where AAA1 had been. A board is its serial number: AAA1 goes offline
// with a reason naming both serials, its run fails with that reason (client, run.json, index),
// BBB2 is a new board entry, and the log says so. The script: this test, with the same --link
// path for both emulators (what a reused pty behind a stale link amounts to).
#include <gtest/gtest.h>

#include "regress_daemon.hpp"

namespace daemon_test {
namespace {

json board_entry(const json& boards, const std::string& serial) {
  for (const json& b : boards["boards"])
    if (b["serial"] == serial) return b;
  return json();
}

TEST(Regress009, AnotherSerialOnTheOldPortIsAnotherBoard) {
  TempDir dir("r009");
  EmuOptions a;
  a.serial = "AAA1";
  a.speed = 2;  // a run that lasts while the emulators are swapped
  auto emu = std::make_unique<Emulator>(dir, "board", a);
  Daemon d(dir, {emu->link()});
  auto cal = d.ctl_async({"--json", "--board", "AAA1", "calibrate", "--on-device", "--seed", "3",
                          "--samples", "1000", "--generations", "300"},
                         "cal");
  const fs::path board_dir = fs::path(d.data_dir()) / "boards" / "AAA1";
  // Running on the board (the index has its dataset id), not merely asked for.
  ASSERT_TRUE(wait_running_on_board(d, 60));

  emu->kill();
  EmuOptions b;
  b.serial = "BBB2";
  emu = std::make_unique<Emulator>(dir, "board", b);

  // The run on AAA1 fails, naming both boards; it does not carry on as a run of BBB2.
  const CtlResult r = Daemon::finish(*cal, 120);
  EXPECT_EQ(r.code, 5) << r.out << r.err;  // board_offline
  EXPECT_NE(r.err.find("AAA1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("BBB2"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("rebooted"), std::string::npos) << r.err;

  // BBB2 is a new board entry, online on the same port; AAA1 stays listed, offline, with why.
  ASSERT_TRUE(d.wait_online("BBB2", 60));
  const json boards = d.ctl({"--json", "boards"}).doc();
  const json old = board_entry(boards, "AAA1");
  const json now = board_entry(boards, "BBB2");
  ASSERT_FALSE(old.is_null()) << boards;
  ASSERT_FALSE(now.is_null()) << boards;
  EXPECT_EQ(old["state"], "offline") << old;
  EXPECT_NE(old["reason"].get<std::string>().find("BBB2"), std::string::npos) << old;
  EXPECT_EQ(now["state"], "online") << now;
  EXPECT_EQ(now["id"], "BBB2");
  EXPECT_EQ(now["link"]["reboots"], 0) << "a new board, not a reboot of the old one: " << now;
  // Asking AAA1 for anything says it is offline, and why; BBB2 answers.
  const CtlResult ping_old = d.ctl({"--board", "AAA1", "ping"});
  EXPECT_EQ(ping_old.code, 5);
  EXPECT_NE(ping_old.err.find("BBB2"), std::string::npos) << ping_old.err;
  EXPECT_EQ(d.ctl({"--board", "BBB2", "ping"}).code, 0);
  EXPECT_EQ(d.ctl({"ping"}).code, 0) << "the only live board is the default one";

  // The run's record ends with that status and reason, in run.json and in the index.
  const fs::path run = fs::directory_iterator(board_dir)->path();
  const json rj = read_json(run / "run.json");
  EXPECT_EQ(rj["status"], "board_offline") << rj;
  EXPECT_NE(rj.value("reason", "").find("BBB2"), std::string::npos) << rj;
  const json runs = d.ctl({"--json", "--board", "AAA1", "runs"}).doc();
  ASSERT_EQ(runs["runs"].size(), 1u) << runs;
  EXPECT_EQ(runs["runs"][0]["status"], "board_offline") << runs;
  EXPECT_NE(runs["runs"][0]["reason"].get<std::string>().find("BBB2"), std::string::npos) << runs;

  // The log says so: AAA1 offline for good, BBB2 a new board.
  const std::string log = read_file(dir / "ahrsd.log");
  EXPECT_NE(log.find("board AAA1 on " + emu->link() + ": offline for good"), std::string::npos) << log;
  EXPECT_NE(log.find("BBB2 is a new board"), std::string::npos) << log;

  // AAA1 back on the port: the old entry goes, AAA1 is online again, BBB2 is the one listed offline.
  emu->kill();
  emu = std::make_unique<Emulator>(dir, "board", a);
  ASSERT_TRUE(d.wait_online("AAA1", 60));
  const json after = d.ctl({"--json", "boards"}).doc();
  EXPECT_EQ(after["boards"].size(), 2u) << after;
  EXPECT_EQ(board_entry(after, "AAA1")["state"], "online") << after;
  EXPECT_EQ(board_entry(after, "BBB2")["state"], "offline") << after;
}

}  // namespace
}  // namespace daemon_test
