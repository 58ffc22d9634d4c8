// A small host for the end-to-end tests: ahrs-emu as a child process, and a protocol client on
// the pty that follows PROTOCOL.md section 8 (200 ms reply timeout from the last byte sent,
// up to 3 retries with identical bytes and a 0x00 before each; after that the board is offline:
// hello with a new session, then the request again as a new one).
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

struct Received {
  proto::FrameHeader header;
  std::vector<uint8_t> payload;
  proto::Frame frame() const;
};

struct ClientStats {
  uint32_t requests = 0;
  uint32_t retries = 0;     // resends after a timeout
  uint32_t offline = 0;     // requests that needed a new session after 4 attempts
  uint32_t stale = 0;       // replies dropped: not for the outstanding request
  uint32_t event_gaps = 0;  // lost events (gaps in the event seq)
};

class Client {
 public:
  // Opens the slave (or the --link path) in raw mode.
  explicit Client(const std::string& path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Opens a new session (random id). Throws when the board does not answer.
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
  bool next_event(Received& out, double timeout_s);
  // Drops every queued event.
  void clear_events() { events_.clear(); }

  // Reads what the board sent for up to timeout_s (events are queued).
  void pump(double timeout_s);
  // True once reads fail: the port went away (emulator hang-up or exit).
  bool hung_up() const { return hung_up_; }
  // Closes and opens the path again (after a hang-up).
  void reopen();

  const ClientStats& stats() const { return stats_; }
  const proto::DecoderCounters& decoder() const { return decoder_.counters(); }
  uint32_t session() const { return session_; }

  double reply_timeout_s = 0.2;
  int retries = 3;
  bool recover_offline = true;  // false: give up after the retries (e.g. the board is gone)

 private:
  // Sends the encoded request and waits for the reply to seq (type check by the caller).
  bool exchange(const proto::EncodedFrame& req, proto::MsgType type, uint32_t seq,
                Received& reply);
  bool exchange_with_recovery(const std::function<proto::Status(uint32_t, uint32_t,
                                                                proto::EncodedFrame&)>& encode,
                              proto::MsgType type, Received& reply);
  void send(const uint8_t* p, size_t n);
  void open_port();

  std::string path_;
  int fd_ = -1;
  bool hung_up_ = false;
  proto::FrameDecoder decoder_;
  uint32_t session_ = 0;
  uint32_t seq_ = 0;
  bool have_event_seq_ = false;
  uint32_t event_seq_ = 0;
  std::deque<Received> events_;
  std::deque<Received> replies_;
  ClientStats stats_{};
};

}  // namespace emu_test

#include "emu_client_impl.hpp"
