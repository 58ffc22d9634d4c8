// Under umask 000 the socket was bound 0777 and chmod-ed 0660 after (a window in which anyone
// could connect), and records and logs were created 0644 in 0755 folders. Now the socket is
// born 0660 and everything in the data directory is 0750 (folders) or 0640 (files), in the
// socket's group. The window itself is too short to catch every time; the modes of the files,
// which the same umask decides, are checked on every run.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "harness.hpp"
#include "regress_util.hpp"

namespace daemon_test {
namespace {

struct Umask {
  mode_t old;
  explicit Umask(mode_t m) : old(::umask(m)) {}
  ~Umask() { ::umask(old); }
};

mode_t mode_of(const std::string& p) {
  struct stat st {};
  EXPECT_EQ(::lstat(p.c_str(), &st), 0) << p;
  return st.st_mode;
}

TEST(Regress003, SocketRecordsAndLogAreNotWorldReadable) {
  TempDir dir("r003");
  Umask wide(0);
  Emulator emu(dir, "board", EmuOptions{});
  Daemon d(dir, {emu.link()});
  // A host calibration writes a run: its folder, dataset, result and the index.
  // (Its outcome does not matter here: a refused run is recorded too.)
  d.ctl({"calibrate", "--host", "--method", "lm", "--samples", "600"}, 300);
  struct stat sock {};
  ASSERT_EQ(::stat(d.socket().c_str(), &sock), 0);
  EXPECT_EQ(sock.st_mode & 07777, 0660u);
  EXPECT_EQ(mode_of(dir / "ahrsd.log") & 0777, 0640u);
  EXPECT_EQ(mode_of(d.data_dir()) & 0777, 0750u);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(d.data_dir())) {
    struct stat st {};
    ASSERT_EQ(::lstat(e.path().c_str(), &st), 0);
    if (S_ISDIR(st.st_mode)) {
      EXPECT_EQ(st.st_mode & 0777, 0750u) << e.path();
    } else if (S_ISREG(st.st_mode)) {
      EXPECT_EQ(st.st_mode & 0777, 0640u) << e.path();
      ++files;
    }
    EXPECT_EQ(st.st_gid, sock.st_gid) << e.path();
  }
  EXPECT_GE(files, 1u) << "the daemon wrote no files";
}

}  // namespace
}  // namespace daemon_test
