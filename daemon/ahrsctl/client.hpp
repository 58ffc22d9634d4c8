// ahrsctl's side of the control socket (daemon/CONTROL.md): one connection, one request at a
// time, events handed to a callback until the reply arrives.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace ahrs::ahrsctl {

using ojson = nlohmann::ordered_json;

// What ahrsctl prints as its one line on stderr, and its exit code.
class CtlError : public std::runtime_error {
 public:
  CtlError(int exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

inline constexpr int kExitFailed = 1;     // the command failed (board, verification, ...)
inline constexpr int kExitUsage = 2;      // bad options
inline constexpr int kExitNoDaemon = 3;   // no daemon on the socket, or it went away

class Client {
 public:
  // Connects; CtlError(kExitNoDaemon, "no daemon at PATH (reason)") when nobody listens.
  explicit Client(std::string socket_path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends {"id", "cmd", params...} and waits for the reply; on_event gets every event of this
  // request on the way. Returns the reply's result; a reply with ok false throws
  // CtlError(kExitFailed, its message), with the error's code in error_code().
  ojson call(const std::string& cmd, ojson params,
             const std::function<void(const ojson& event)>& on_event = {});
  const std::string& last_error_code() const { return last_error_code_; }

 private:
  std::string read_line();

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

}  // namespace ahrs::ahrsctl
