// ahrsctl's side of the control socket (daemon/CONTROL.md): one connection, one request at a
// time, events handed to a callback until the reply arrives.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "ahrs/error.hpp"

namespace ahrs::ahrsctl {

using ojson = nlohmann::ordered_json;

// ahrsctl's exit codes (one table; `ahrsctl --help` and daemon/CONTROL.md list them).
inline constexpr int kExitFailed = 1;        // the command failed for another reason
inline constexpr int kExitUsage = 2;         // bad options or parameters, or which board is unclear
inline constexpr int kExitNoDaemon = 3;      // no daemon on the socket, or it went away
inline constexpr int kExitNotFound = 4;      // no such board (or the daemon has none)
inline constexpr int kExitOffline = 5;       // the board does not answer, or dropped out
inline constexpr int kExitBusy = 6;          // the board is busy with another calibration
inline constexpr int kExitGate = 7;          // a quality gate refused the calibration
inline constexpr int kExitDifferent = 8;     // verification DIFFERENT, or store refused (not verified)
inline constexpr int kExitInterrupted = 130; // Ctrl-C (SIGINT) or SIGTERM: the run was cancelled

// The exit code of an error code of the daemon (CONTROL.md) or of ahrsctl itself.
int exit_code_of(const std::string& error_code);

// ahrsctl's exit code of an error: by its code when it has one, else by its fault.
int exit_code_of(const Error& e);
// The error code ahrsctl reports: the error's own (the daemon's, or ahrsctl's "different",
// "swing_failed"), else its fault's: usage, no_daemon, interrupted, internal or failed.
std::string code_of(const Error& e);

// Thrown out of a call when the interrupt flag (set_interrupt_flag) is raised by a signal.
struct Interrupted {};

class Client {
 public:
  // Connects; ahrs::Error (link, code no_daemon) "no daemon at PATH (reason)" when nobody
  // listens.
  explicit Client(std::string socket_path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends {"id", "cmd", params...} and waits for the reply; on_event gets every event of this
  // request on the way. Returns the reply's result; a reply with ok false throws ahrs::Error
  // with its message and code, and the code's fault (ahrs/control_codes.hpp).
  ojson call(const std::string& cmd, ojson params,
             const std::function<void(const ojson& event)>& on_event = {});
  // The two halves of call: send (returns the request's id) and wait for that id's reply.
  long send(const std::string& cmd, ojson params);
  ojson wait(long id, const std::function<void(const ojson& event)>& on_event = {});
  const std::string& last_error_code() const { return last_error_code_; }
  // While *flag is non-zero, a read interrupted by a signal throws Interrupted (nullptr: off).
  void set_interrupt_flag(const volatile int* flag) { interrupt_ = flag; }
  // Shuts the connection down from another thread: a call blocked in it fails at once with
  // no_daemon (the daemon then ends what this connection started, cancelling a calibrate).
  void shutdown();

 private:
  std::string read_line();
  const volatile int* interrupt_ = nullptr;

  std::string path_;
  int fd_ = -1;
  long next_id_ = 1;
  std::string buffer_;
  std::string last_error_code_;
};

// The socket ahrsd chose, by the daemon's own rule: $XDG_RUNTIME_DIR/ahrsd.sock, else
// DATA-DIR/ahrsd.sock (data_dir as given to `ahrsd --data-dir`, else the daemon's default data
// directory). Without a data_dir, $AHRSD_SOCKET comes first.
std::string default_socket(const std::string& data_dir = {});

// The system service's socket (packaging/ahrsd.service.in passes it to ahrsd --socket).
inline constexpr const char* kSystemSocket = "/run/ahrsd/ahrsd.sock";

// The socket to connect to when none was given: default_socket(data_dir), except that on a
// bench PC running the system service, where the personal default holds no socket and
// system_socket does, the service's. Never with a data_dir or $AHRSD_SOCKET: those say which
// daemon is meant.
std::string find_socket(const std::string& data_dir = {},
                        const std::string& system_socket = kSystemSocket);

}  // namespace ahrs::ahrsctl
