// swing's `out` was a path the client picked and the daemon created, following symlinks, with
// the daemon's rights (often root): a group member could make it write anywhere. The daemon now
// refuses the parameter and writes only in its data directory; ahrsctl swing --out writes the
// files itself, with the user's rights, from the content the daemon returns.
#include <gtest/gtest.h>

#include <fstream>

#include "harness.hpp"

namespace daemon_test {
namespace {

TEST(Regress007, TheDaemonWritesNowhereAClientNames) {
  TempDir dir("r007");
  EmuOptions o;
  o.speed = 20;
  Emulator emu(dir, "board", o);
  Daemon d(dir, {emu.link()});
  // A symlink the client controls, pointing into a directory it may not write in (here only
  // by convention: the test runs as one user): nothing is created there.
  const std::string target = dir / "not-yours";
  fs::create_directory(target);
  fs::create_symlink(target, dir / "trap");
  RawSocket sock(d.socket());
  sock.send("{\"id\":1,\"cmd\":\"swing\",\"settle_s\":0,\"out\":\"" + (dir / "trap") + "/x\"}\n");
  const json r = sock.reply(60);
  EXPECT_EQ(r["ok"], false) << r;
  EXPECT_EQ(r["error"]["code"], "bad_parameter") << r;
  EXPECT_FALSE(fs::exists(target + "/x")) << "the daemon created a directory a client named";

  // ahrsctl --out: the files appear, written by ahrsctl, equal to the record's.
  const std::string out = dir / "out";
  const CtlResult s = d.ctl({"--json", "swing", "--settle", "1", "--out", out + "/"});
  ASSERT_TRUE(s.code == 0 || s.code == 1) << s.err;
  const json doc = s.doc();
  EXPECT_FALSE(doc.contains("swing_csv"));
  const std::string record = doc["record"];
  EXPECT_EQ(read_file(out + "/swing.csv"), read_file(record + "/swing.csv"));
  EXPECT_EQ(json::parse(read_file(out + "/swing.json"))["rms"], doc["rms"]);
  ASSERT_EQ(doc["files"].size(), 2u);
  EXPECT_EQ(doc["files"][0], out + "/swing.csv");  // no doubled slash

  // A place the user cannot write in: refused before anything moves (usage, exit 2).
  std::ofstream(dir / "file") << "x";
  const CtlResult bad = d.ctl({"swing", "--settle", "1", "--out", (dir / "file") + "/sub"});
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("not a directory"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace daemon_test
