// A small host for the end-to-end tests: ahrs-emu as a child process, and the tests' protocol
// client on its pty: the daemon's own board link (ahrs/link/blocking_client.hpp, PROTOCOL.md
// section 8: sessions, retries with identical bytes, the offline judgement), with the calls the
// tests are written in. A request the link gives up on is sent once more after the board is
// back (a new session), as a host that recovers does. The link also opens a new session by
// itself when the board stops answering its idle ping; a new session stops the board's streams,
// so a test that streams across a lossy link may need to turn them on again.
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ahrs/link/blocking_client.hpp"
#include "ahrs/protocol/protocol.hpp"

namespace emu_test {

namespace proto = ahrs::protocol;

// Raises a test failure with a message (the tests catch nothing: gtest reports it).
struct ClientError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string emu_binary();

// ahrs-emu running as a child. The destructor kills it (SIGKILL) if it still runs, so a failing
// test never leaves an emulator behind.
class EmuProcess {
 public:
  // Starts ahrs-emu with these arguments and waits up to 20 s for the pty path on stdout.
  explicit EmuProcess(const std::vector<std::string>& args);
  ~EmuProcess();
  EmuProcess(const EmuProcess&) = delete;
  EmuProcess& operator=(const EmuProcess&) = delete;

  // Sends sig and waits up to timeout_s; the exit code (>= 0) or -signal. Kills it and throws
  // on timeout.
  int stop(int sig, double timeout_s = 20.0);
  // Waits for the process to end by itself; throws on timeout.
  int wait(double timeout_s);

  const std::string& pty() const { return pty_; }
  pid_t pid() const { return pid_; }
  // What the emulator wrote on stderr so far.
  std::string stderr_text() const;

 private:
  int reap(int status);

  pid_t pid_ = -1;
  int out_ = -1;
  std::string pty_;
  std::string err_path_;
  bool exited_ = false;
};

using Received = ahrs::link::Event;

struct ClientStats {
  uint32_t requests = 0;
  uint32_t retries = 0;     // resends after a timeout
  uint32_t offline = 0;     // requests sent again after the board was judged offline
  uint32_t stale = 0;       // replies dropped: not for the outstanding request
  uint32_t event_gaps = 0;  // lost events (gaps in the event seq)
  uint64_t dropped_events = 0;  // events the client's queue dropped, unread (it was full)
};

class Client {
 public:
  // Opens the slave (or the --link path) and starts opening a session.
  explicit Client(const std::string& path);

  // Waits for the session (up to 20 s) and returns the board's info. Throws when the board does
  // not answer.
  proto::Info hello();

  // Sends req and waits for its reply; true with reply filled, false with nack filled. Throws
  // after the offline recovery fails too.
  template <class Req, class Rep>
  bool call(const Req& req, Rep& reply, proto::Nack& nack);
  // The same for requests answered by ack; returns the ack value, throws on a nack.
  template <class Req>
  uint32_t command(const Req& req);

  // Next event of type E within timeout_s (other events are dropped); false on timeout.
  template <class E>
  bool wait_event(E& out, double timeout_s);
  // Next event of any type within timeout_s; false on timeout.
  bool next_event(Received& out, double timeout_s) { return link_.next_event(out, timeout_s); }
  // Drops every queued event.
  void clear_events() { link_.take_events(); }

  // Runs the link for timeout_s (events are queued).
  void pump(double timeout_s) { link_.pump(timeout_s); }
  // True once the port went away (emulator hang-up or exit) since the client opened it or
  // reopen() was called; the link opens the path again by itself.
  bool hung_up() const { return link_.stats().port_losses > losses_; }
  // Waits until the link has the port open again with a session (after a hang-up).
  void reopen();

  ClientStats stats() const;
  const proto::DecoderCounters& decoder() const { return link_.stats().decoder; }
  uint32_t session() const { return link_.link().session(); }

  bool recover_offline = true;  // false: give up when the link does (e.g. the board is gone)

 private:
  // Waits for the board to be back after the link gave up on a request (counted in offline);
  // false when that is not to be tried. Throws when the board does not come back.
  bool recovered(const char* name, const ahrs::link::Response& r);

  ahrs::link::BlockingClient link_;
  uint64_t losses_ = 0;
  uint32_t offline_ = 0;
};

}  // namespace emu_test

#include "emu_client_impl.hpp"
