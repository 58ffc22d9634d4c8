// End-to-end harness: the real ahrs-emu, ahrsd and ahrsctl binaries as child processes on
// temporary paths. Every child runs in its own process group with PR_SET_PDEATHSIG, and the
// destructors kill the groups, so a failing (or crashing) test never leaves a process behind.
#pragma once
#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace daemon_test {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct HarnessError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using test_util::TempDir;

class Process {
 public:
  // Starts argv[0] with stdout and stderr into the given files, stdin from /dev/null.
  Process(std::vector<std::string> argv, const std::string& out, const std::string& err);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // The exit code (>= 0) or -signal. Kills the group and throws after timeout_s.
  int wait(double timeout_s);
  // Sends sig to the process group.
  void signal(int sig);
  bool running();
  pid_t pid() const { return pid_; }
  const std::string& out_path() const { return out_; }
  const std::string& err_path() const { return err_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  std::string out_, err_;
};

std::string read_file(const std::string& path);

struct EmuOptions {
  std::string serial = "EMU-T1";
  double speed = 10;
  std::string fault;
  std::string nv;       // empty: in memory
  std::string truth;    // empty: none
  std::vector<std::string> extra;
};

// ahrs-emu on dir/<name> (the --link symlink), ready once its pty path is printed.
class Emulator {
 public:
  Emulator(const TempDir& dir, const std::string& name, const EmuOptions& o);
  const std::string& link() const { return link_; }
  Process& process() { return *proc_; }
  // SIGTERM and wait; the exit code.
  int stop();
  // SIGKILL, wait, and remove the link it could not remove itself.
  void kill();

 private:
  std::string link_;
  std::unique_ptr<Process> proc_;
};

struct CtlResult {
  int code = -1;
  std::string out, err;
  json doc() const;  // stdout parsed as JSON (throws HarnessError naming the output)
};

class Daemon {
 public:
  // ahrsd on the given ports with its socket, data dir and log in dir; returns once the socket
  // answers and every board is online (or throws).
  Daemon(const TempDir& dir, const std::vector<std::string>& ports,
         std::vector<std::string> extra = {});
  ~Daemon();
  const std::string& socket() const { return socket_; }
  const std::string& data_dir() const { return data_; }
  Process& process() { return *proc_; }

  // ahrsctl --socket SOCKET args..., waited for up to timeout_s.
  CtlResult ctl(const std::vector<std::string>& args, double timeout_s = 120) const;
  // The same, started in the background (for concurrent commands); collect with finish().
  std::unique_ptr<Process> ctl_async(const std::vector<std::string>& args, std::string tag) const;
  static CtlResult finish(Process& p, double timeout_s);

  // Polls `boards` until the board is online, up to timeout_s; false otherwise.
  bool wait_online(const std::string& board, double timeout_s) const;
  // SIGTERM and wait; the exit code.
  int stop();

 private:
  const TempDir& dir_;
  std::string socket_, data_;
  std::unique_ptr<Process> proc_;
  mutable int calls_ = 0;
};

// A raw connection to the control socket, for malformed requests.
class RawSocket {
 public:
  explicit RawSocket(const std::string& path);
  ~RawSocket();
  void send(const std::string& bytes);
  // The next line, within timeout_s (throws HarnessError on timeout or close).
  std::string line(double timeout_s = 10);
  json reply(double timeout_s = 10) { return json::parse(line(timeout_s)); }

 private:
  int fd_ = -1;
  std::string buf_;
};

}  // namespace daemon_test
