// ahrsd's command line (CLI11).
#pragma once
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace ahrs::ahrsd {

struct DaemonOptions {
  std::vector<std::string> ports;  // --port, opened and kept for the daemon's whole life
  bool watch = false;              // --watch: also open USB serial ports as they appear
  std::string watch_dir = "/dev/ahrs";  // --watch also takes every entry of this folder
  std::string socket;              // control socket; default $XDG_RUNTIME_DIR/ahrsd.sock
  std::string data_dir;            // records, index, log; default $XDG_DATA_HOME/ahrsd
  std::string log_file;            // default <data-dir>/ahrsd.log
  std::string log_level = "info";
  uint32_t baud = 115200;
  uint32_t reply_timeout_ms = 200;
  uint32_t retries = 3;
  uint32_t watch_interval_ms = 1000;
  size_t max_request_bytes = 65536;  // longest control request line
  size_t max_clients = 64;           // control connections at once (--max-clients)
  size_t client_queue_kib = 4096;    // replies queued for one client that does not read
  size_t total_queue_kib = 32768;    // the same, all clients together
};

// The configuration file ahrsd reads when --config does not name another (a missing one is no
// error): where the package and ahrsd.service put it.
inline constexpr const char* kDefaultConfig = "/etc/ahrsd.conf";

// Returns -1 to run, else the exit code (0 after --help, 2 after a usage error, with the
// one-line reason printed on stderr). Fills the defaults that depend on the environment.
int parse_options(int argc, char** argv, DaemonOptions& out);

// The default control socket: $XDG_RUNTIME_DIR/ahrsd.sock, else <data-dir>/ahrsd.sock.
std::string default_socket(const std::string& data_dir);
// The default data directory: $XDG_DATA_HOME/ahrsd, else $HOME/.local/share/ahrsd.
std::string default_data_dir();

}  // namespace ahrs::ahrsd
