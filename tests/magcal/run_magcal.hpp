// Runs the real magcal binary (MAGCAL_BIN, from a CMake generator expression) with arguments,
// optionally feeding a file on standard input, and captures its exit code, stdout and stderr.
#pragma once
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

extern char** environ;

namespace magcal_test {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

// A fresh directory per test process, removed when the process ends.
inline const std::filesystem::path& scratch() {
  struct Dir {
    std::filesystem::path path;
    Dir()
        : path(std::filesystem::temp_directory_path() /
               ("magcal_test_" + std::to_string(static_cast<long>(getpid())))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline Run run_magcal(const std::vector<std::string>& args, const std::string& stdin_file = "") {
  static int counter = 0;
  const std::string tag = std::to_string(++counter);
  const auto out_path = scratch() / ("out" + tag), err_path = scratch() / ("err" + tag);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, stdin_file.empty() ? "/dev/null" : stdin_file.c_str(),
                                   O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<std::string> all{MAGCAL_BIN};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, MAGCAL_BIN, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " MAGCAL_BIN);
  int status = 0;
  waitpid(pid, &status, 0);
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

inline std::filesystem::path data_dir() {
  return std::filesystem::path(AHRS_SOURCE_DIR) / "tests" / "data" / "magcal";
}

inline std::filesystem::path shared_data() {
  return std::filesystem::path(AHRS_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace magcal_test
