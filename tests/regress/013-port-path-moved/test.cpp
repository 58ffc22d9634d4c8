// Found by the hour-long soak (bench/soak): after kill -9 of an emulator, ahrsd reopened its
// --link while the link still pointed at the dead pty, which a second emulator (another serial)
// had just received; when the first emulator came back and re-pointed its link, ahrsd stayed on
// the second board's pty for good ("board SOAK00 not back online within 300 s", and two ports
// on one pty fighting over its sessions). A port is its path: when the path names another
// device than the one open, the link closes the port and opens the path again.
// The script: a port path (a symlink, as /dev/serial/by-id/... and the emulator's --link are)
// re-pointed from one emulator's pty to another's while both stay alive.
#include <gtest/gtest.h>
#include <unistd.h>

#include "regress_daemon.hpp"

namespace daemon_test {
namespace {

void point(const fs::path& link, const fs::path& target) {
  const fs::path tmp = link.string() + ".new";
  fs::remove(tmp);
  fs::create_symlink(fs::canonical(target), tmp);
  fs::rename(tmp, link);  // atomic, as udev and the emulator replace a link
}

TEST(Regress013, APortPathThatNamesAnotherDeviceIsOpenedAgain) {
  TempDir dir("r013");
  EmuOptions a;
  a.serial = "MOVE1";
  EmuOptions b;
  b.serial = "MOVE2";
  Emulator first(dir, "first", a);
  Emulator second(dir, "second", b);
  const fs::path port = dir / "port";
  point(port, first.link());
  Daemon d(dir, {port.string()});
  ASSERT_TRUE(d.wait_online("MOVE1", 60));

  point(port, second.link());
  // The port now leads to MOVE2: a new board entry on the same port, MOVE1 offline with why.
  ASSERT_TRUE(d.wait_online("MOVE2", 60)) << read_file(dir / "ahrsd.log");
  const json boards = d.ctl({"--json", "boards"}).doc();
  bool old_offline = false;
  for (const json& e : boards["boards"])
    if (e["serial"] == "MOVE1") old_offline = e["state"] == "offline";
  EXPECT_TRUE(old_offline) << boards;
  EXPECT_NE(read_file(dir / "ahrsd.log").find(port.string() + " now names another device"),
            std::string::npos);

  // And back: MOVE1 answers on the port again.
  point(port, first.link());
  EXPECT_TRUE(d.wait_online("MOVE1", 60)) << read_file(dir / "ahrsd.log");
}

}  // namespace
}  // namespace daemon_test
