// A number beyond a double's range (1e999) made nlohmann throw out_of_range, which the request
// parser did not catch: the connection's reader died without closing, no reply came, nothing
// was logged, and the descriptor leaked. Enough of them exhausted the descriptors and the
// accept loop spun on EMFILE. Now: a reply for each request, descriptors released, back-off on
// EMFILE, and a connection limit refused with a message.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <fstream>
#include <vector>

#include "harness.hpp"
#include "regress_util.hpp"

namespace daemon_test {
namespace {

using regress::connect_unix;
using regress::send_all;

std::string requests() { return read_file(REGRESS_DIR "/requests.jsonl"); }

bool has_lines(const std::string& s, size_t n) { return regress::count_lines(s) >= n; }

TEST(Regress001, EveryRequestGetsAReplyAndDescriptorsAreReleased) {
  TempDir dir("r001");
  Emulator emu(dir, "board", EmuOptions{});
  Daemon d(dir, {emu.link()});
  const int fd = connect_unix(d.socket());
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(send_all(fd, requests()));
  const std::string text = regress::read_until(fd, 20, [](const std::string& s) { return has_lines(s, 2); });
  ::close(fd);
  ASSERT_EQ(regress::count_lines(text), 2u) << text;
  const json first = json::parse(text.substr(0, text.find('\n')));
  EXPECT_EQ(first["ok"], false);
  EXPECT_EQ(first["error"]["code"], "bad_request");
  EXPECT_NE(first["error"]["message"].get<std::string>().find("1e999"), std::string::npos) << first;
  const json second = json::parse(text.substr(text.find('\n') + 1));
  EXPECT_EQ(second["id"], 2);
  EXPECT_EQ(second["ok"], true);

  // 100 clients send the bad request and hang up: the daemon ends up with the descriptors it
  // had before (give it time: the machine may be loaded).
  const pid_t pid = d.process().pid();
  const size_t before = regress::open_fds(pid);
  for (int i = 0; i < 100; ++i) {
    const int c = connect_unix(d.socket());
    ASSERT_GE(c, 0);
    send_all(c, "{\"id\":1,\"cmd\":\"ping\",\"x\":1e999}\n");
    ::close(c);
  }
  EXPECT_TRUE(regress::eventually(30, [&] { return regress::open_fds(pid) <= before; }))
      << regress::open_fds(pid) << " descriptors open, " << before << " before";
  EXPECT_EQ(d.ctl({"ping"}).code, 0);
}

// Under a 48-descriptor limit, 60 idle clients: the daemon backs off instead of spinning
// (one log line per episode, not thousands), and serves again once they leave.
TEST(Regress001, OutOfDescriptorsBacksOffAndRecovers) {
  TempDir dir("r001b");
  Emulator emu(dir, "board", EmuOptions{});
  const std::string sock = dir / "ahrsd.sock", log = dir / "ahrsd.log";
  Process p({"/usr/bin/prlimit", "--nofile=48:48", AHRSD_BIN, "--socket", sock, "--data-dir",
             dir / "data", "--log", log, "--port", emu.link(), "--max-clients", "1000"},
            dir / "ahrsd.out", dir / "ahrsd.err");
  ASSERT_TRUE(regress::eventually(30, [&] { return fs::exists(sock); }));
  std::vector<int> held;
  for (int i = 0; i < 60; ++i) {
    const int c = connect_unix(sock);  // the kernel's backlog accepts what the daemon cannot
    if (c >= 0) held.push_back(c);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const std::string during = read_file(log);
  EXPECT_LE(regress::count_in(during, "accept failed"), 3u) << "the accept loop spins";
  EXPECT_GE(regress::count_in(during, "accept failed"), 1u) << "the limit was not reached";
  for (int c : held) ::close(c);
  const std::string ctl_out = dir / "ctl.out";
  bool pinged = regress::eventually(60, [&] {
    Process ctl({AHRSCTL_BIN, "--socket", sock, "ping"}, ctl_out, dir / "ctl.err");
    return ctl.wait(30) == 0;
  });
  EXPECT_TRUE(pinged) << read_file(dir / "ctl.err");
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(30), 0);
}

// --max-clients 3: the fourth client is told why, in one error line, and closed.
TEST(Regress001, ConnectionLimitIsRefusedWithAMessage) {
  TempDir dir("r001c");
  Emulator emu(dir, "board", EmuOptions{});
  Daemon d(dir, {emu.link()}, {"--max-clients", "3"});
  std::vector<int> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(connect_unix(d.socket()));
    ASSERT_GE(held.back(), 0);
    ASSERT_TRUE(send_all(held.back(), "{\"id\":1,\"cmd\":\"ping\"}\n"));
    const std::string r = regress::read_until(held.back(), 20, [](const std::string& s) { return has_lines(s, 1); });
    ASSERT_EQ(json::parse(r)["ok"], true) << r;  // served: counted as a client
  }
  const int extra = connect_unix(d.socket());
  ASSERT_GE(extra, 0);
  const std::string r = regress::read_until(extra, 20);  // until the daemon closes it
  ::close(extra);
  ASSERT_EQ(regress::count_lines(r), 1u) << r;
  const json refusal = json::parse(r);
  EXPECT_EQ(refusal["error"]["code"], "too_many_clients");
  EXPECT_NE(refusal["error"]["message"].get<std::string>().find("at most 3"), std::string::npos);
  for (int c : held) ::close(c);
  EXPECT_TRUE(regress::eventually(30, [&] { return d.ctl({"ping"}, 30).code == 0; }));
}

}  // namespace
}  // namespace daemon_test
