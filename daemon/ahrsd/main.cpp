// ahrsd: the host daemon of the AHRS bench. See daemon/CONTROL.md for its control interface and
// `ahrsd --help` for its options.
#include <sys/stat.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <spdlog/spdlog.h>

#include "daemon.hpp"
#include "logging.hpp"
#include "options.hpp"

namespace {

namespace asio = boost::asio;
using namespace ahrs::ahrsd;

// After shutdown: every 50 ms, until no operation runs any more (then the io_context runs out
// of work and returns), or 10 s have passed (a stuck operation must not keep the daemon up).
void wait_operations(Daemon& d, asio::steady_timer& t, int ticks_left, bool& forced) {
  if (d.operations() == 0) {
    d.finish_shutdown();
    return;
  }
  if (ticks_left == 0) {
    forced = true;
    d.io().stop();
    return;
  }
  t.expires_after(std::chrono::milliseconds(50));
  t.async_wait([&d, &t, ticks_left, &forced](const boost::system::error_code& ec) {
    if (!ec) wait_operations(d, t, ticks_left - 1, forced);
  });
}

// SIGINT/SIGTERM: stop accepting, stop the boards, let every operation end (none writes half a
// file: each record file is written atomically), and return. SIGHUP: reopen the log.
void wait_signals(asio::signal_set& signals, Daemon& d, asio::steady_timer& watchdog,
                  bool& forced) {
  signals.async_wait([&](const boost::system::error_code& ec, int sig) {
    if (ec) return;
    if (sig == SIGHUP) {
      reopen_log();
      wait_signals(signals, d, watchdog, forced);
      return;
    }
    d.shutdown(sig == SIGINT ? "SIGINT" : "SIGTERM");
    signals.cancel();
    wait_operations(d, watchdog, 200, forced);
  });
}

}  // namespace

int main(int argc, char** argv) {
  DaemonOptions o;
  const int code = parse_options(argc, argv, o);
  if (code >= 0) return code;
  std::signal(SIGPIPE, SIG_IGN);
  // Records and logs are the bench's: readable by the socket's group, by nobody else, whatever
  // umask the daemon was started with (directories 0750, files 0640).
  ::umask(0027);
  try {
    std::filesystem::create_directories(o.data_dir);
    start_log(o.log_file, o.log_level);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ahrsd: %s\n", e.what());
    return 1;
  }
  asio::io_context io;
  bool forced = false;
  {
    Daemon d(io, o);
    // Before start(), which opens the socket, closes out runs an earlier daemon left running
    // and opens the boards (seconds with many records): a SIGTERM meanwhile (systemd stopping a
    // daemon that is starting) is held and handled as a clean stop once the loop runs, instead
    // of killing the process by the default action.
    asio::signal_set signals(io, SIGINT, SIGTERM, SIGHUP);
    try {
      d.start();
    } catch (const std::exception& e) {
      spdlog::error("ahrsd: {}", e.what());
      spdlog::shutdown();
      return 1;
    }
    asio::steady_timer watchdog(io);
    wait_signals(signals, d, watchdog, forced);
    io.run();
    if (forced) {
      // Something did not end in time: leave without running destructors against handlers
      // that are still queued. Every record file on disk is complete (atomic writes).
      spdlog::warn("ahrsd: stopped with operations still running");
      spdlog::shutdown();
      std::_Exit(0);
    }
  }
  spdlog::info("ahrsd: stopped");
  spdlog::shutdown();
  return 0;
}
