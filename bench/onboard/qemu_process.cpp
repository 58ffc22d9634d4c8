#include "qemu_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <cstdio>
#include <sstream>
#include <thread>

namespace onboard {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

QemuBoard::QemuBoard(const QemuPaths& paths, const std::vector<std::string>& args) {
  char tmpl[] = "/tmp/qemu-board-stderr-XXXXXX";
  const int err_fd = ::mkstemp(tmpl);
  if (err_fd < 0)
    throw ahrs::Error(ahrs::Fault::io, "cannot create a temporary file for run-qemu's stderr");
  err_path_ = tmpl;
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(err_fd);
    throw ahrs::Error(ahrs::Fault::io, "pipe failed");
  }
  std::vector<std::string> argv_s{paths.run_qemu, "--machine", paths.machine, "--elf", paths.elf};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  pid_ = ::fork();
  if (pid_ < 0) throw ahrs::Error(ahrs::Fault::io, "fork failed");
  if (pid_ == 0) {
    ::dup2(out[1], 1);
    ::dup2(err_fd, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err_fd);

  // The first line on stdout is the pty path.
  std::string line;
  const auto t0 = Clock::now();
  bool eof = false;
  while (line.find('\n') == std::string::npos && !eof && since(t0) < 30.0) {
    pollfd p{out[0], POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    char buf[256];
    const ssize_t n = ::read(out[0], buf, sizeof buf);
    if (n <= 0) eof = true;
    else line.append(buf, static_cast<size_t>(n));
  }
  ::close(out[0]);
  const size_t nl = line.find('\n');
  if (nl == std::string::npos) {
    const std::string msgs = messages();
    if (running()) ::kill(pid_, SIGKILL);
    int status = 0;
    if (!exited_) ::waitpid(pid_, &status, 0);
    exited_ = true;
    throw ahrs::Error(ahrs::Fault::io, "run-qemu did not report its pty: " + msgs);
  }
  pty_ = line.substr(0, nl);
}

QemuBoard::~QemuBoard() {
  if (!exited_ && pid_ > 0) {
    try {
      stop(10.0);
    } catch (const ahrs::Error&) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  if (!err_path_.empty()) ::unlink(err_path_.c_str());
}

int QemuBoard::reap(int status) {
  exited_ = true;
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  return exit_code_;
}

bool QemuBoard::running() {
  if (exited_) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    reap(status);
    return false;
  }
  return true;
}

int QemuBoard::stop(double timeout_s, int sig) {
  if (!running()) return exit_code_;
  ::kill(pid_, sig);
  const auto t0 = Clock::now();
  while (since(t0) < timeout_s) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) return reap(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  reap(status);
  throw ahrs::Error(ahrs::Fault::io, "run-qemu did not stop within the timeout; killed");
}

std::string QemuBoard::messages() const {
  std::ifstream f(err_path_);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool QemuBoard::wait_for_message(const std::string& text, double timeout_s) const {
  const auto t0 = Clock::now();
  for (;;) {
    if (messages().find(text) != std::string::npos) return true;
    if (since(t0) > timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::optional<std::pair<uint32_t, uint32_t>> QemuBoard::stack_high_water() const {
  static const std::string kTag = ": stack high-water ";  // after either port's prefix
  const std::string text = messages();
  std::optional<std::pair<uint32_t, uint32_t>> last;
  for (size_t at = text.find(kTag); at != std::string::npos; at = text.find(kTag, at + 1)) {
    unsigned used = 0, size = 0;
    if (std::sscanf(text.c_str() + at + kTag.size(), "%u of %u bytes", &used, &size) == 2)
      last = std::make_pair(static_cast<uint32_t>(used), static_cast<uint32_t>(size));
  }
  return last;
}

}  // namespace onboard
