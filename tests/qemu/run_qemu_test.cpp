// scripts/run-qemu itself: bad input refused with a one-line error naming it and nothing
// written, and a clean stop on SIGINT that removes its link.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "qemu_process.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace onboard;

QemuPaths paths() { return {AHRS_RUN_QEMU, AHRS_FIRMWARE_ELF}; }

using test_util::TempDir;

// Starts run-qemu expecting it to fail before the board runs; returns its messages.
std::string failure_of(const QemuPaths& p, const std::vector<std::string>& args) {
  try {
    QemuBoard board(p, args);
  } catch (const ahrs::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "run-qemu started";
  return "";
}

TEST(RunQemu, RefusesAnNvFileOfAnotherSize) {
  TempDir dir("run-qemu");
  const fs::path nv = dir.path() / "short.bin";
  std::ofstream(nv) << std::string(100, 'x');
  const std::string msg = failure_of(paths(), {"--nv", nv.string()});
  EXPECT_NE(msg.find("--nv " + nv.string() + ": 100 bytes, expected 4096"), std::string::npos)
      << msg;
  EXPECT_EQ(fs::file_size(nv), 100u) << "the file must stay as it was";
}

TEST(RunQemu, RefusesAMissingImage) {
  QemuPaths p = paths();
  p.elf = "/nonexistent/firmware.elf";
  const std::string msg = failure_of(p, {});
  EXPECT_NE(msg.find("firmware image /nonexistent/firmware.elf not found"), std::string::npos)
      << msg;
}

TEST(RunQemu, RefusesAnNvPathWithSpaces) {
  TempDir dir("run-qemu");
  const fs::path nv = dir.path() / "with space.bin";
  const std::string msg = failure_of(paths(), {"--nv", nv.string()});
  EXPECT_NE(msg.find("must not contain spaces"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(nv));
}

TEST(RunQemu, CreatesAnErasedNvFileLinksThePtyAndStopsCleanlyOnSigint) {
  TempDir dir("run-qemu");
  const fs::path nv = dir.path() / "nv.bin";
  const fs::path link = dir.path() / "board";
  QemuBoard board(paths(), {"--nv", nv.string(), "--link", link.string()});
  ASSERT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::read_symlink(link).string(), board.pty());
  ASSERT_EQ(fs::file_size(nv), 4096u);
  std::ifstream f(nv, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, std::string(4096, '\xff'));
  // The image's console messages reach run-qemu's stderr.
  EXPECT_TRUE(board.wait_for_message(
      "ahrs-mps2: boot: preset rouv, seed 1, envelope 180, serial MPS2-0001, nv " + nv.string(),
      20.0))
      << board.messages();
  EXPECT_EQ(board.stop(15.0, SIGINT), 0) << board.messages();
  EXPECT_FALSE(fs::exists(link) || fs::is_symlink(link));
}

// A restart where the new board comes up before the old one has finished stopping: the old one
// must leave the link alone once it points at the new board's pty.
TEST(RunQemu, LeavesALinkThatANewerBoardTookOver) {
  TempDir dir("run-qemu");
  const fs::path link = dir.path() / "board";
  QemuBoard old_board(paths(), {"--link", link.string()});
  QemuBoard new_board(paths(), {"--link", link.string()});
  ASSERT_NE(old_board.pty(), new_board.pty());
  EXPECT_EQ(fs::read_symlink(link).string(), new_board.pty());
  EXPECT_EQ(old_board.stop(), 0) << old_board.messages();
  ASSERT_TRUE(fs::is_symlink(link)) << "the old board removed the new board's link";
  EXPECT_EQ(fs::read_symlink(link).string(), new_board.pty());
  EXPECT_EQ(new_board.stop(), 0) << new_board.messages();
  EXPECT_FALSE(fs::is_symlink(link));
}

}  // namespace
