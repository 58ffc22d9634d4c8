#include "client.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "ahrs/control_codes.hpp"

namespace ahrs::ahrsctl {

int exit_code_of(const std::string& code) {
  static const struct {
    const char* code;
    int exit;
  } table[] = {
      {"usage", kExitUsage},           {"bad_parameter", kExitUsage},
      {"unknown_command", kExitUsage}, {"bad_request", kExitUsage},
      {"ambiguous_board", kExitUsage}, {"no_daemon", kExitNoDaemon},
      {"shutting_down", kExitNoDaemon}, {"no_board", kExitNotFound},
      {"board_not_found", kExitNotFound}, {"board_offline", kExitOffline},
      {"board_rebooted", kExitOffline}, {"board_busy", kExitBusy},
      {"gate_refused", kExitGate},     {"different", kExitDifferent},
      {"not_verified", kExitDifferent}, {"interrupted", kExitInterrupted},
  };
  for (const auto& row : table)
    if (code == row.code) return row.exit;
  return kExitFailed;
}

int exit_code_of(const Error& e) {
  if (!e.code().empty()) return exit_code_of(e.code());
  switch (e.fault()) {
    case Fault::usage:
    case Fault::input: return kExitUsage;
    case Fault::link: return kExitNoDaemon;
    case Fault::interrupted: return kExitInterrupted;
    case Fault::refused:
    case Fault::failed:
    case Fault::store:
    case Fault::io:
    case Fault::internal: return kExitFailed;
  }
  return kExitFailed;
}

std::string code_of(const Error& e) {
  if (!e.code().empty()) return e.code();
  switch (e.fault()) {
    case Fault::usage:
    case Fault::input: return "usage";
    case Fault::link: return "no_daemon";
    case Fault::interrupted: return "interrupted";
    case Fault::internal: return "internal";
    case Fault::refused:
    case Fault::failed:
    case Fault::store:
    case Fault::io: return "failed";
  }
  return "failed";
}

std::string default_socket(const std::string& data_dir) {
  if (data_dir.empty())
    if (const char* s = std::getenv("AHRSD_SOCKET"); s != nullptr && s[0] != '\0') return s;
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x != nullptr && x[0] != '\0')
    return std::string(x) + "/ahrsd.sock";
  if (!data_dir.empty()) return data_dir + "/ahrsd.sock";
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && x[0] != '\0')
    return std::string(x) + "/ahrsd/ahrsd.sock";
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] != '\0')
    return std::string(h) + "/.local/share/ahrsd/ahrsd.sock";
  return "./ahrsd-data/ahrsd.sock";
}

namespace {

Error no_daemon(const std::string& message) { return Error(Fault::link, message, "no_daemon"); }

bool is_socket(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
}

}  // namespace

std::string find_socket(const std::string& data_dir, const std::string& system_socket) {
  const std::string personal = default_socket(data_dir);
  const char* env = std::getenv("AHRSD_SOCKET");
  const bool chosen = !data_dir.empty() || (env != nullptr && env[0] != '\0');
  if (chosen || is_socket(personal) || !is_socket(system_socket)) return personal;
  return system_socket;
}

Client::Client(std::string socket_path) : path_(std::move(socket_path)) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path_.size() >= sizeof addr.sun_path)
    throw no_daemon("no daemon at " + path_ + " (path too long for a socket)");
  std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw no_daemon(std::string("socket: ") + std::strerror(errno));
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw no_daemon("no daemon at " + path_ + " (" + why + ")");
  }
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

void Client::shutdown() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

std::string Client::read_line() {
  for (;;) {
    const size_t nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    // Checked before each read too: a signal that came between two reads (events arrive every
    // 250 ms) is seen at the next one.
    if (interrupt_ != nullptr && *interrupt_ != 0) throw Interrupted{};
    char buf[65536];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && errno == EINTR) {
      if (interrupt_ != nullptr && *interrupt_ != 0) throw Interrupted{};
      continue;
    }
    if (n <= 0) throw no_daemon("the daemon at " + path_ + " closed the connection");
    buffer_.append(buf, static_cast<size_t>(n));
  }
}

ojson Client::call(const std::string& cmd, ojson params,
                   const std::function<void(const ojson&)>& on_event) {
  return wait(send(cmd, std::move(params)), on_event);
}

long Client::send(const std::string& cmd, ojson params) {
  const long id = next_id_++;
  ojson req{{"id", id}, {"cmd", cmd}};
  for (auto& [k, v] : params.items())
    if (!v.is_null()) req[k] = v;
  const std::string line = req.dump() + "\n";
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t w = ::send(fd_, line.data() + done, line.size() - done, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw no_daemon("the daemon at " + path_ + " closed the connection");
    done += static_cast<size_t>(w);
  }
  return id;
}

ojson Client::wait(long id, const std::function<void(const ojson&)>& on_event) {
  for (;;) {
    const std::string text = read_line();
    ojson msg = ojson::parse(text, nullptr, false);
    if (msg.is_discarded() || !msg.is_object())
      throw Error(Fault::failed, "the daemon sent a line that is not a JSON object");
    if (msg.value("id", ojson()) != ojson(id)) continue;  // another request's
    if (msg.contains("event")) {
      if (on_event) on_event(msg);
      continue;
    }
    if (msg.value("ok", false)) return msg.value("result", ojson::object());
    const ojson err = msg.value("error", ojson::object());
    last_error_code_ = err.value("code", "error");
    throw Error(control::fault_of(last_error_code_).value_or(Fault::failed),
                err.value("message", "the daemon reported an error"), last_error_code_);
  }
}

}  // namespace ahrs::ahrsctl
