#include "options.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>

#include "ahrs/version.hpp"

namespace ahrs::ahrsd {

std::string default_data_dir() {
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && x[0] != '\0')
    return std::string(x) + "/ahrsd";
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] != '\0')
    return std::string(h) + "/.local/share/ahrsd";
  return "./ahrsd-data";
}

std::string default_socket(const std::string& data_dir) {
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x != nullptr && x[0] != '\0')
    return std::string(x) + "/ahrsd.sock";
  return data_dir + "/ahrsd.sock";
}

int parse_options(int argc, char** argv, DaemonOptions& o) {
  CLI::App cli{
      "ahrsd: owns the AHRS boards on serial ports (sessions, retries, reconnection), records "
      "every calibration run, and serves ahrsctl on a Unix-domain socket (daemon/CONTROL.md).\n"
      "Runs in the foreground until SIGINT or SIGTERM; SIGHUP reopens the log file."};
  cli.set_config("--config", kDefaultConfig,
                 "configuration file: option = value lines with the long option names (see "
                 "ahrsd.conf); read when present; the command line wins")
      ->capture_default_str();
  cli.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error
  cli.add_option("--port", o.ports, "serial port of a board (repeatable): /dev/ttyUSB0, a pty, "
                                    "or ahrs-emu's --link path");
  cli.add_flag("--watch", o.watch, "also open USB serial ports as they are plugged in, and drop "
                                   "them when removed");
  cli.add_option("--watch-dir", o.watch_dir,
                 "with --watch, also every entry of this folder is a board, as it appears and "
                 "until it goes (the udev rule's links; any serial port or pty link will do)")
      ->capture_default_str();
  cli.add_option("--socket", o.socket, "control socket (default $XDG_RUNTIME_DIR/ahrsd.sock, "
                                       "else DATA-DIR/ahrsd.sock)");
  cli.add_option("--data-dir", o.data_dir, "where runs are recorded (default "
                                           "$XDG_DATA_HOME/ahrsd or ~/.local/share/ahrsd)");
  cli.add_option("--log", o.log_file, "rotating log file (default DATA-DIR/ahrsd.log)");
  cli.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->capture_default_str();
  cli.add_option("--baud", o.baud, "baud rate of the serial ports")
      ->check(CLI::IsMember({9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600}))
      ->capture_default_str();
  cli.add_option("--reply-timeout-ms", o.reply_timeout_ms,
                 "reply timeout before a retry (PROTOCOL.md section 8)")
      ->check(CLI::Range(10u, 10000u))
      ->capture_default_str();
  cli.add_option("--retries", o.retries, "resends before a board is offline")
      ->check(CLI::Range(0u, 20u))
      ->capture_default_str();
  cli.add_option("--watch-interval-ms", o.watch_interval_ms, "how often --watch lists the ports")
      ->check(CLI::Range(100u, 60000u))
      ->capture_default_str();
  cli.set_version_flag("--version", "ahrsd " AHRS_VERSION, "print the version and exit");
  cli.add_option("--max-clients", o.max_clients,
                 "control connections served at once; one more is refused with a message")
      ->check(CLI::Range(size_t{1}, size_t{4096}))
      ->capture_default_str();
  cli.add_option("--client-queue-kib", o.client_queue_kib,
                 "replies queued for a client that does not read them before it is disconnected")
      ->check(CLI::Range(size_t{64}, size_t{1} << 20))
      ->capture_default_str();
  cli.add_option("--total-queue-kib", o.total_queue_kib,
                 "the same for all clients together (the longest queues are cut first)")
      ->check(CLI::Range(size_t{64}, size_t{1} << 22))
      ->capture_default_str();
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ahrsd: %s (see ahrsd --help)\n", e.what());
    return 2;
  }
  if (o.ports.empty() && !o.watch) {
    std::fprintf(stderr, "ahrsd: no board: give --port PATH or --watch (see ahrsd --help)\n");
    return 2;
  }
  if (o.data_dir.empty()) o.data_dir = default_data_dir();
  if (o.socket.empty()) o.socket = default_socket(o.data_dir);
  if (o.log_file.empty()) o.log_file = o.data_dir + "/ahrsd.log";
  return -1;
}

}  // namespace ahrs::ahrsd
