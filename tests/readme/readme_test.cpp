// README.md runs as written: every ```sh block, whatever blocks are added later, run by bash in a
// fresh directory laid out as a checkout (build/ is this build, ../shared the shared data), each
// command echoed so a failure names its line. A command is skipped only when it matches an entry
// of kSkipped below, which says why; the test prints every skip.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Skip {
  const char* contains;  // a command line containing this is not run
  const char* why;
};

// The only commands not run, each with its reason.
constexpr Skip kSkipped[] = {
    {"/dev/tty", "needs a real board on a serial port"},
    {"scripts/test", "the whole test suite, which runs this test: it would run itself"},
    {"scripts/demo",
     "runs scripts/setup (apt-get as root, and a build of the source tree's build/) from inside "
     "a build's own tests; the same chain (emulator, on-device calibration, verify, store) runs "
     "in tests/daemon"},
    {"scripts/station-demo",
     "starts 8 emulators and a daemon from the source tree's build/; it runs in CTest on this "
     "build as scripts_station_demo (tests/station)"},
    {"scripts/setup", "apt-get as root and a build of the source tree's build/, as scripts/demo"},
    {"sudo ", "installs into the system (a package, a service, a group): tests/install installs "
              "the same files into a temporary prefix and the .deb into a folder, and runs them"},
    {"ahrsctl boards; ahrsctl info", "talks to the system service the lines above started"},
};

struct Block {
  int line = 0;                     // README line of the opening ```sh
  std::vector<std::string> lines;  // the block's lines, continuations joined
};

std::vector<Block> sh_blocks(const fs::path& readme) {
  std::ifstream in(readme);
  std::vector<Block> blocks;
  std::string text;
  int number = 0;
  bool inside = false;
  while (std::getline(in, text)) {
    ++number;
    if (!inside && text.rfind("```sh", 0) == 0 && text.find_first_not_of(' ', 5) == std::string::npos) {
      inside = true;
      blocks.push_back({number, {}});
    } else if (inside && text.rfind("```", 0) == 0) {
      inside = false;
    } else if (inside) {
      std::vector<std::string>& l = blocks.back().lines;
      if (!l.empty() && !l.back().empty() && l.back().back() == '\\') {
        l.back().pop_back();
        l.back() += text;
      } else {
        l.push_back(text);
      }
    }
  }
  EXPECT_FALSE(inside) << readme << ": a ```sh block is not closed";
  return blocks;
}

const Skip* skip_of(const std::string& line) {
  const std::string command = line.substr(0, line.find('#'));
  for (const Skip& s : kSkipped)
    if (command.find(s.contains) != std::string::npos) return &s;
  return nullptr;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A checkout-like directory: root/repo with build -> this build, root/shared -> the shared data.
fs::path make_checkout(const std::string& tag) {
  const fs::path root = fs::temp_directory_path() /
                        ("readme_test_" + std::to_string(static_cast<long>(getpid())) + "_" + tag);
  fs::remove_all(root);
  fs::create_directories(root / "repo");
  fs::create_directory_symlink(AHRS_BINARY_DIR, root / "repo" / "build");
  const fs::path shared = fs::path(AHRS_SOURCE_DIR) / ".." / "shared";
  if (fs::exists(shared)) fs::create_directory_symlink(fs::canonical(shared), root / "shared");
  return root;
}

TEST(Readme, EveryShellBlockRunsAsWritten) {
  const fs::path readme = fs::path(AHRS_SOURCE_DIR) / "README.md";
  const std::vector<Block> blocks = sh_blocks(readme);
  ASSERT_FALSE(blocks.empty()) << readme << " has no ```sh block";
  int ran = 0;
  for (const Block& b : blocks) {
    std::string script = "set -e -o pipefail -x\n";
    int commands = 0;
    for (const std::string& line : b.lines) {
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      if (const Skip* s = skip_of(line)) {
        std::printf("README.md:%d block: skipped '%s': %s\n", b.line, line.c_str(), s->why);
        continue;
      }
      script += line + "\n";
      ++commands;
    }
    if (commands == 0) continue;
    ++ran;
    const fs::path root = make_checkout(std::to_string(b.line));
    const fs::path sh = root / "block.sh", out = root / "out", err = root / "err";
    std::ofstream(sh) << script;
    const std::string cmd = "cd '" + (root / "repo").string() + "' && bash '" + sh.string() +
                            "' >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    const std::string e = slurp(err);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "README.md:" << b.line << ": the block failed (exit "
        << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << "); its commands (+) and stderr:\n"
        << e;
    if (!HasFailure()) fs::remove_all(root);
  }
  std::printf("README.md: %zu sh blocks, %d run\n", blocks.size(), ran);
  EXPECT_GT(ran, 0);
}

}  // namespace
