#include "emu_client.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace emu_test {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

std::string emu_binary() { return std::string(AHRS_BINARY_DIR) + "/firmware/ports/emu/ahrs-emu"; }

// ---------------------------------------------------------------------------------------------

EmuProcess::EmuProcess(const std::vector<std::string>& args) {
  char tmpl[] = "/tmp/ahrs-emu-stderr-XXXXXX";
  const int err = mkstemp(tmpl);
  if (err < 0) throw ClientError("mkstemp failed");
  err_path_ = tmpl;
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw ClientError("pipe failed");
  const std::string bin = emu_binary();
  std::vector<std::string> all{bin};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw ClientError("fork failed");
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
    dup2(out[1], STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  ::close(out[1]);
  ::close(err);
  out_ = out[0];
  // The first line on stdout is the pty path.
  const auto start = Clock::now();
  std::string line;
  while (line.empty() || line.back() != '\n') {
    pollfd p{out_, POLLIN, 0};
    if (since(start) > 20.0 || ::poll(&p, 1, 100) < 0) break;
    if (!(p.revents & (POLLIN | POLLHUP))) continue;
    char c;
    const ssize_t n = ::read(out_, &c, 1);
    if (n <= 0) break;
    line.push_back(c);
  }
  if (line.empty() || line.back() != '\n')
    throw ClientError("ahrs-emu printed no pty path; stderr: " + stderr_text());
  line.pop_back();
  pty_ = line;
}

EmuProcess::~EmuProcess() {
  if (pid_ > 0 && !exited_) {
    ::kill(pid_, SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
  }
  if (out_ >= 0) ::close(out_);
  if (!err_path_.empty()) ::unlink(err_path_.c_str());
}

int EmuProcess::reap(int status) {
  exited_ = true;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int EmuProcess::wait(double timeout_s) {
  const auto start = Clock::now();
  for (;;) {
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) return reap(st);
    if (since(start) > timeout_s) throw ClientError("ahrs-emu did not exit in time");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int EmuProcess::stop(int sig, double timeout_s) {
  if (exited_) throw ClientError("ahrs-emu already exited");
  ::kill(pid_, sig);
  try {
    return wait(timeout_s);
  } catch (const ClientError&) {
    ::kill(pid_, SIGKILL);
    int st;
    ::waitpid(pid_, &st, 0);
    exited_ = true;
    throw;
  }
}

std::string EmuProcess::stderr_text() const {
  std::ifstream in(err_path_);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------

namespace {

ahrs::link::LinkOptions link_options(const std::string& path) {
  ahrs::link::LinkOptions o;
  o.path = path;
  return o;
}

}  // namespace

Client::Client(const std::string& path) : link_(link_options(path)) {}

proto::Info Client::hello() {
  try {
    return link_.connect(20.0);
  } catch (const ahrs::Error& e) {
    throw ClientError(std::string("hello: ") + e.what());
  }
}

void Client::reopen() {
  losses_ = link_.stats().port_losses;
  hello();
}

bool Client::recovered(const char* name, const ahrs::link::Response& r) {
  using ahrs::link::Outcome;
  if (r.outcome == Outcome::error || r.outcome == Outcome::stopped || !recover_offline)
    return false;
  ++offline_;
  try {
    link_.connect(20.0);
  } catch (const ahrs::Error& e) {
    throw ClientError(std::string(name) + ": " + r.error + "; then " + e.what());
  }
  return true;
}

ClientStats Client::stats() const {
  const ahrs::link::LinkStats& l = link_.stats();
  ClientStats s;
  s.requests = static_cast<uint32_t>(l.requests);
  s.retries = static_cast<uint32_t>(l.retries);
  s.offline = offline_;
  s.stale = static_cast<uint32_t>(l.stale_replies);
  s.event_gaps = static_cast<uint32_t>(l.lost_events);
  s.dropped_events = link_.dropped_events();
  return s;
}

}  // namespace emu_test
