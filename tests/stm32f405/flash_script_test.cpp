// scripts/flash: the command it would run for each probe (--dry-run), and its refusals (a bad
// probe, a missing image, dfu without a .bin), each with exit status 2 and a message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct ScriptRun {
  int code;
  std::string out;  // stdout and stderr
};

ScriptRun run(const std::string& args) {
  const std::string cmd = std::string(AHRS_SOURCE_DIR) + "/scripts/flash " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ScriptRun r{-1, ""};
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class FlashScript : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flash-script-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "img.elf") << "elf";
    std::ofstream(dir_ / "img.bin") << "bin";
    std::ofstream(dir_ / "only.elf") << "elf";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(FlashScript, StlinkProgramsVerifiesAndResetsThroughOpenOcd) {
  const ScriptRun r = run("--dry-run " + path("img.elf"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("openocd -f interface/stlink.cfg -f target/stm32f4x.cfg"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("verify\\ reset\\ exit"), std::string::npos) << r.out;
  // A .bin has no addresses: the flash base is given.
  const ScriptRun b = run("--dry-run " + path("img.bin"));
  EXPECT_NE(b.out.find("0x08000000"), std::string::npos) << b.out;
}

TEST_F(FlashScript, DfuWritesTheBinBesideTheElfAtTheFlashBase) {
  const ScriptRun r = run("--probe dfu --dry-run " + path("img.elf"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("dfu-util -d 0483:df11 -a 0 -s 0x08000000:leave -D " + path("img.bin")),
            std::string::npos)
      << r.out;
}

TEST_F(FlashScript, RefusesWhatItCannotFlash) {
  ScriptRun r = run("--probe jtag --dry-run " + path("img.elf"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("expected stlink or dfu"), std::string::npos) << r.out;
  r = run("--dry-run " + path("missing.elf"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not found"), std::string::npos) << r.out;
  r = run("--probe dfu --dry-run " + path("only.elf"));
  EXPECT_EQ(r.code, 2) << "no .bin beside the .elf";
  EXPECT_NE(r.out.find("only.bin not found"), std::string::npos) << r.out;
}

}  // namespace
