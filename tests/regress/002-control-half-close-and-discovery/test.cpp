// A client that half-closed after writing (`echo REQUEST | socat - UNIX-CONNECT:SOCK`) got no
// reply to a ping: the daemon closed the connection at end of input, before the reply. And
// `ahrsd --data-dir D` without XDG_RUNTIME_DIR listens in D/, where ahrsctl did not look.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <set>

#include "harness.hpp"
#include "regress_util.hpp"

namespace daemon_test {
namespace {

TEST(Regress002, HalfClosedClientGetsItsReplies) {
  TempDir dir("r002");
  Emulator emu(dir, "board", EmuOptions{});
  Daemon d(dir, {emu.link()});
  const int fd = regress::connect_unix(d.socket());
  ASSERT_GE(fd, 0);
  // Three requests, the last one without its newline, then end of input.
  ASSERT_TRUE(regress::send_all(
      fd, "{\"id\":1,\"cmd\":\"ping\"}\n{\"id\":2,\"cmd\":\"info\"}\n{\"id\":3,\"cmd\":\"boards\"}"));
  ASSERT_EQ(::shutdown(fd, SHUT_WR), 0);
  const std::string text = regress::read_until(fd, 30);  // until the daemon closes
  ::close(fd);
  ASSERT_EQ(regress::count_lines(text), 3u) << text;
  std::set<int> ids;
  size_t at = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t nl = text.find('\n', at);
    const json r = json::parse(text.substr(at, nl - at));
    EXPECT_EQ(r["ok"], true) << r;
    ids.insert(r["id"].get<int>());
    at = nl + 1;
  }
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3}));
}

TEST(Regress002, AhrsctlFindsTheSocketByTheDaemonsDataDir) {
  TempDir dir("r002b");
  Emulator emu(dir, "board", EmuOptions{});
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  const std::string saved = xdg ? xdg : "";
  ::unsetenv("XDG_RUNTIME_DIR");
  ::unsetenv("AHRSD_SOCKET");
  const std::string data = dir / "data";
  Process p({AHRSD_BIN, "--data-dir", data, "--port", emu.link()}, dir / "ahrsd.out",
            dir / "ahrsd.err");
  const bool up = regress::eventually(30, [&] { return fs::exists(data + "/ahrsd.sock"); });
  auto ctl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), AHRSCTL_BIN);
    Process c(args, dir / "ctl.out", dir / "ctl.err");
    return c.wait(60);
  };
  const int with_dir = up ? ctl({"--data-dir", data, "ping"}) : -1;
  const int help = ctl({"--help"});
  if (!saved.empty()) ::setenv("XDG_RUNTIME_DIR", saved.c_str(), 1);
  ASSERT_TRUE(up) << read_file(dir / "ahrsd.err");
  EXPECT_EQ(with_dir, 0) << read_file(dir / "ctl.err");
  EXPECT_EQ(help, 0);
  const std::string text = read_file(dir / "ctl.out");
  EXPECT_NE(text.find("AHRSD_SOCKET"), std::string::npos) << text;
  EXPECT_NE(text.find("--data-dir"), std::string::npos) << text;
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(30), 0);
}

}  // namespace
}  // namespace daemon_test
