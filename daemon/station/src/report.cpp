#include "ahrs/station/report.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace ahrs::station {
namespace fs = std::filesystem;

std::string report_script() {
  if (const char* env = std::getenv("AHRS_STATION_REPORT_SCRIPT"); env != nullptr && *env != '\0')
    return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed =
        exe.parent_path().parent_path() / "share/ahrsbench/station_report.py";
    if (fs::exists(installed)) return installed.string();
  }
  return AHRS_STATION_REPORT_SOURCE;
}

namespace {

// Runs python3 SCRIPT BATCH OUT; returns its exit status and its stderr.
int run_script(const std::vector<std::string>& argv, std::string& err) {
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) throw Error(Fault::io, "report: cannot make a pipe");
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(Fault::io, "report: cannot fork");
  if (pid == 0) {
    ::dup2(pipe_fd[1], 2);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    _exit(127);
  }
  ::close(pipe_fd[1]);
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    err.append(buf, static_cast<size_t>(n));
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// $AHRS_PYTHON, else Debian's interpreter (where python3-matplotlib is installed, whatever
// python3 comes first on PATH), else python3.
std::string python() {
  if (const char* env = std::getenv("AHRS_PYTHON"); env != nullptr && *env != '\0') return env;
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

}  // namespace

void write_report(const std::string& batch_dir, const std::string& out_dir) {
  const std::string script = report_script();
  if (!fs::exists(script))
    throw Error(Fault::io, "report: " + script + ": the report script is missing");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(Fault::io, "report: " + out_dir + ": cannot create: " + ec.message());
  std::string err;
  const int rc = run_script({python(), script, batch_dir, out_dir}, err);
  while (!err.empty() && err.back() == '\n') err.pop_back();
  if (rc == 127) throw Error(Fault::io, "report: cannot run python3 (Debian python3)");
  if (rc != 0)
    throw Error(rc == 2 ? Fault::input : Fault::failed,
                err.empty() ? "report: " + script + " exited " + std::to_string(rc) : err);
}

}  // namespace ahrs::station
