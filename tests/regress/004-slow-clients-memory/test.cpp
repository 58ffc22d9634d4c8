// Four clients streaming without reading took the daemon from 7 to 256 MB before they were cut
// off, and the memory stayed taken. Now each client's queue is bounded in bytes, so is the sum
// over all clients (the longest queues are cut first), and the memory is given back.
#include <gtest/gtest.h>

#include <vector>

#include "harness.hpp"
#include "regress_util.hpp"

namespace daemon_test {
namespace {

TEST(Regress004, NonReadingClientsAreCutAtTheBoundsAndMemoryIsReturned) {
  TempDir dir("r004");
  Emulator emu(dir, "board", EmuOptions{});
  Daemon d(dir, {emu.link()}, {"--client-queue-kib", "1024", "--total-queue-kib", "2048"});
  const pid_t pid = d.process().pid();
  const long base = regress::rss_kib(pid);
  std::vector<int> clients;
  for (int i = 0; i < 4; ++i) {
    clients.push_back(regress::connect_unix(d.socket()));
    ASSERT_GE(clients.back(), 0);
    // Never read: the replies pile up in the daemon.
    ASSERT_TRUE(regress::send_all(
        clients.back(), "{\"id\":1,\"cmd\":\"stream\",\"count\":10000000,\"timeout_s\":600}\n"));
  }
  long peak = base;
  const bool all_cut = regress::eventually(300, [&] {
    peak = std::max(peak, regress::rss_kib(pid));
    return regress::count_in(read_file(dir / "ahrsd.log"), "do not read their replies") +
               regress::count_in(read_file(dir / "ahrsd.log"), "does not read its replies") >=
           4;
  });
  EXPECT_TRUE(all_cut) << read_file(dir / "ahrsd.log");
  // The bounds are 2 MiB of queued text; the JSON objects, the socket buffers and malloc's
  // rounding add to that, but nothing near the 32 MiB per client of before.
  EXPECT_LT(peak - base, 24 * 1024) << "RSS " << base << " KiB before, peak " << peak << " KiB";
  EXPECT_TRUE(regress::eventually(30, [&] { return regress::rss_kib(pid) - base < 8 * 1024; }))
      << "RSS " << base << " KiB before, " << regress::rss_kib(pid) << " KiB after the cut";
  for (int c : clients) ::close(c);
  EXPECT_EQ(d.ctl({"ping"}).code, 0);
}

}  // namespace
}  // namespace daemon_test
