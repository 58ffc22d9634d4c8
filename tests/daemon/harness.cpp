#include "harness.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace daemon_test {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Process::Process(std::vector<std::string> argv, const std::string& out, const std::string& err)
    : out_(out), err_(err) {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) throw HarnessError("fork failed");
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the test died before prctl
    const int in = ::open("/dev/null", O_RDONLY);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || o < 0 || e < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // also from here, so the group exists before any signal
}

Process::~Process() {
  if (!reaped_) {
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
  } else {
    ::kill(-pid_, SIGKILL);  // anything the process left in its group
  }
}

bool Process::running() {
  if (reaped_) return false;
  const pid_t r = ::waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

int Process::wait(double timeout_s) {
  const auto t0 = Clock::now();
  while (running()) {
    if (since(t0) > timeout_s) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      reaped_ = true;
      throw HarnessError("process " + std::to_string(pid_) + " still running after " +
                         std::to_string(timeout_s) + " s (killed); stderr: " + read_file(err_));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : -WTERMSIG(status_);
}

void Process::signal(int sig) {
  if (!reaped_) ::kill(-pid_, sig);
}

// --- Emulator -------------------------------------------------------------------------------

Emulator::Emulator(const TempDir& dir, const std::string& name, const EmuOptions& o)
    : link_(dir / name) {
  std::vector<std::string> argv{AHRS_EMU_BIN, "--link", link_, "--serial", o.serial,
                                "--speed", std::to_string(o.speed)};
  if (!o.fault.empty()) argv.insert(argv.end(), {"--fault", o.fault});
  if (!o.nv.empty()) argv.insert(argv.end(), {"--nv", o.nv});
  if (!o.truth.empty()) argv.insert(argv.end(), {"--truth", o.truth});
  argv.insert(argv.end(), o.extra.begin(), o.extra.end());
  static int n = 0;
  const std::string tag = name + "." + std::to_string(++n);
  proc_ = std::make_unique<Process>(argv, dir / (tag + ".out"), dir / (tag + ".err"));
  const auto t0 = Clock::now();
  while (read_file(proc_->out_path()).find('\n') == std::string::npos) {
    if (!proc_->running())
      throw HarnessError("ahrs-emu exited at start: " + read_file(proc_->err_path()));
    if (since(t0) > 30) throw HarnessError("ahrs-emu printed no pty path within 30 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

int Emulator::stop() {
  proc_->signal(SIGTERM);
  return proc_->wait(30);
}

void Emulator::kill() {
  proc_->signal(SIGKILL);
  (void)proc_->wait(30);
  // A killed emulator cannot remove its link, and the pty it points to may be handed to the
  // next emulator of a test running in parallel: remove it, as a clean exit would.
  std::error_code ec;
  fs::remove(link_, ec);
}

// --- Daemon ---------------------------------------------------------------------------------

json CtlResult::doc() const {
  try {
    return json::parse(out);
  } catch (const json::exception& e) {
    throw HarnessError(std::string("ahrsctl output is not JSON (") + e.what() + "): " + out +
                       " / stderr: " + err);
  }
}

Daemon::Daemon(const TempDir& dir, const std::vector<std::string>& ports,
               std::vector<std::string> extra)
    : dir_(dir), socket_(dir / "ahrsd.sock"), data_(dir / "data") {
  std::vector<std::string> argv{AHRSD_BIN, "--socket", socket_, "--data-dir", data_,
                                "--log", dir / "ahrsd.log", "--log-level", "debug"};
  for (const auto& p : ports) argv.insert(argv.end(), {"--port", p});
  argv.insert(argv.end(), extra.begin(), extra.end());
  proc_ = std::make_unique<Process>(argv, dir / "ahrsd.out", dir / "ahrsd.err");
  const auto t0 = Clock::now();
  for (;;) {
    if (!proc_->running()) throw HarnessError("ahrsd exited at start: " + read_file(proc_->err_path()));
    if (fs::exists(socket_)) break;
    if (since(t0) > 30) throw HarnessError("ahrsd made no socket within 30 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const auto& p : ports)
    if (!wait_online(p, 30)) throw HarnessError("board on " + p + " not online within 30 s");
}

Daemon::~Daemon() = default;

bool Daemon::wait_online(const std::string& board, double timeout_s) const {
  const auto t0 = Clock::now();
  while (since(t0) < timeout_s) {
    const CtlResult r = ctl({"--json", "boards"}, 30);
    if (r.code == 0) {
      const json doc = r.doc();
      for (const auto& b : doc["boards"])
        if ((b["port"] == board || b["id"] == board) && b["state"] == "online") return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::unique_ptr<Process> Daemon::ctl_async(const std::vector<std::string>& args,
                                           std::string tag) const {
  std::vector<std::string> argv{AHRSCTL_BIN, "--socket", socket_};
  argv.insert(argv.end(), args.begin(), args.end());
  for (char& c : tag)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  tag += '.';
  tag += std::to_string(++calls_);
  return std::make_unique<Process>(argv, dir_ / ("ctl." + tag + ".out"),
                                   dir_ / ("ctl." + tag + ".err"));
}

CtlResult Daemon::finish(Process& p, double timeout_s) {
  CtlResult r;
  r.code = p.wait(timeout_s);
  r.out = read_file(p.out_path());
  r.err = read_file(p.err_path());
  return r;
}

CtlResult Daemon::ctl(const std::vector<std::string>& args, double timeout_s) const {
  auto p = ctl_async(args, args.empty() ? "none" : args.back().substr(0, 12));
  return finish(*p, timeout_s);
}

int Daemon::stop() {
  proc_->signal(SIGTERM);
  return proc_->wait(30);
}

// --- Raw socket -----------------------------------------------------------------------------

RawSocket::RawSocket(const std::string& path) {
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    throw HarnessError("cannot connect to " + path);
}

RawSocket::~RawSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void RawSocket::send(const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (w <= 0) throw HarnessError("send to the control socket failed");
    done += static_cast<size_t>(w);
  }
}

std::string RawSocket::line(double timeout_s) {
  const auto t0 = Clock::now();
  for (;;) {
    const size_t nl = buf_.find('\n');
    if (nl != std::string::npos) {
      std::string l = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      return l;
    }
    const double left = timeout_s - since(t0);
    if (left <= 0) throw HarnessError("no reply line within the timeout");
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left * 1000) + 1) <= 0) continue;
    char b[4096];
    const ssize_t n = ::read(fd_, b, sizeof b);
    if (n <= 0) throw HarnessError("the daemon closed the connection");
    buf_.append(b, static_cast<size_t>(n));
  }
}

}  // namespace daemon_test
