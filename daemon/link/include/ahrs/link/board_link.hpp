// The host's end of one board's serial link (PROTOCOL.md sections 2, 6 and 8), on Boost.Asio:
//
//  - the port (a UART, a USB CDC-ACM device or the emulator's pseudo-terminal) is opened,
//    configured (baud, 8N1, no flow control) and read asynchronously through asio::serial_port;
//    when it cannot be opened or goes away (unplugged, emulator stopped) it is closed and opened
//    again every reopen_interval, so a board that comes back is taken back by itself;
//  - a session is opened with hello and a random non-zero session id;
//  - requests are queued and sent one at a time (the protocol allows one outstanding request),
//    matched to their reply by sequence number and type, resent with identical bytes after the
//    reply timeout (a 0x00 first); after the last attempt the board is offline, and hello is
//    sent with a new session id every hello_interval until it answers again;
//  - the link measures itself (PROTOCOL.md section 8, LinkEstimator): the round trip of the
//    requests answered at their first attempt sets the reply timeout (srtt + 4 rttvar, between
//    min_reply_timeout and reply_timeout), and the attempts lost per byte sent and received (a
//    decaying count) set how many attempts a request gets before the board is judged offline:
//    enough that a board that answers is judged offline by bad luck with a chance below 1e-6,
//    at least 1 + retries, at most max_attempts;
//  - nack bad_session (the board rebooted or another host took it) opens a new session and sends
//    the request again as a new one; nack busy waits busy_wait and sends it again, up to
//    busy_limit; sequence_reused is sent again with the next seq;
//  - a board is its serial number: when the port answers hello with another serial than the
//    board the link has known (a stale link or a reused pty now leads to another board), the
//    link retires (below) instead of opening the session, and tells its observer;
//  - an idle online board is pinged every ping_interval, so a board that stops answering is
//    noticed even when nobody asks it anything;
//  - events are handed to the observer; gaps in the event sequence, CRC errors, garbage,
//    stale replies and undecodable payloads are counted.
//
// Everything runs on the io_context's one thread; nothing blocks, so one board never holds up
// another. Every request completes exactly once, always through asio::post (never inside
// request()), with a Response saying what happened.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/async_result.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ahrs/link/link_estimator.hpp"
#include "ahrs/protocol/protocol.hpp"

namespace ahrs::link {

namespace asio = boost::asio;
namespace proto = ahrs::protocol;
using Millis = std::chrono::milliseconds;

struct LinkOptions {
  std::string path;                 // /dev/ttyUSB0, a pty, or the emulator's --link symlink
  uint32_t baud = 115200;
  Millis reply_timeout{200};        // PROTOCOL.md section 8, from the last byte sent: the most
  Millis min_reply_timeout{20};     // the least, however fast the measured round trip
  int retries = 3;                  // resends after a timeout on a clean link (4 attempts)
  int max_attempts = 100;           // on a lossy link, as the measured loss asks
  Millis lossy_budget{5000};        // on a lossy link (LinkEstimator::lossy), a request's least
                                    // time before the board is judged offline
  Millis hello_interval{1000};      // while offline
  Millis ping_interval{1000};       // idle link check
  Millis reopen_interval{1000};     // while the port cannot be opened
  Millis busy_wait{250};
  Millis busy_limit{10000};
};

enum class LinkState : uint8_t {
  closed = 0,      // the port is not open (missing, unplugged, or lost); reopened periodically
  connecting = 1,  // the port is open, no session yet
  online = 2,      // a session is open and the board answers
  offline = 3,     // the board stopped answering; hello every hello_interval
  stopped = 4,     // stop() was called
};
const char* state_name(LinkState s);

struct LinkStats {
  uint64_t requests = 0;       // requests answered (reply or nack)
  uint64_t retries = 0;        // resends after a reply timeout
  uint64_t timeouts = 0;       // requests that got no answer after every attempt
  uint64_t nacks = 0;
  uint64_t stale_replies = 0;  // replies that matched no outstanding request
  uint64_t bad_payloads = 0;   // frames with a valid CRC whose payload did not decode
  uint64_t foreign_frames = 0; // requests, or frames of another protocol version
  uint64_t events = 0;
  uint64_t lost_events = 0;    // gaps in the board's event sequence
  uint64_t sessions = 0;       // sessions opened
  uint64_t reboots = 0;        // new boot_id seen
  uint64_t went_offline = 0;
  uint64_t port_opens = 0;
  uint64_t port_losses = 0;
  uint64_t rx_bytes = 0;
  uint64_t tx_bytes = 0;
  proto::DecoderCounters decoder{};  // summed over every time the port was open
  // The measurements the link adapts to (see the header comment).
  double byte_loss = 0.0;      // attempts lost per byte of request and reply
  double srtt_ms = 0.0;        // smoothed round trip (0: none measured yet)
  double reply_timeout_ms = 0.0;  // the one in use now
};

enum class Outcome : uint8_t {
  reply = 0,    // the reply (header and payload below)
  nack = 1,     // refused by the board: `nack` says why
  offline = 2,  // no answer after every attempt, or the board is offline
  closed = 3,   // the port is not open (or went away during the request)
  stopped = 4,  // the link was stopped
  error = 5,    // the request could not be encoded (a host bug or a bad value)
};
const char* outcome_name(Outcome o);

// A received frame's header and payload as a proto::Frame to decode (it points into payload).
proto::Frame frame_of(const proto::FrameHeader& header, const std::vector<uint8_t>& payload);

struct Response {
  Outcome outcome = Outcome::error;
  proto::FrameHeader header{};
  std::vector<uint8_t> payload;
  proto::Nack nack{};
  std::string error;  // one line, for every outcome but reply

  bool ok() const { return outcome == Outcome::reply; }
  proto::Frame frame() const;
  // Decodes the reply as M. False (why filled) for any other outcome or a payload that does not
  // decode as M.
  template <class M>
  bool decode(M& out, std::string* why = nullptr) const {
    if (outcome != Outcome::reply) {
      if (why != nullptr) *why = error;
      return false;
    }
    proto::DecodeError err;
    if (proto::decode_message(frame(), out, &err) != proto::Status::ok) {
      if (why != nullptr)
        *why = std::string("reply is not a valid ") + M::kName + " (field " + err.field + ": " +
               proto::status_text(err.status) + ")";
      return false;
    }
    return true;
  }
};

// What the link tells its owner. Called on the io_context's thread.
class LinkObserver {
 public:
  virtual void on_link_state(LinkState state, const std::string& why) = 0;
  // A session was opened; rebooted: boot_id differs from the previous session's.
  virtual void on_session(const proto::Info& info, bool rebooted) = 0;
  // An event frame (valid CRC and header; the payload is not yet decoded).
  virtual void on_event(const proto::Frame& frame) = 0;
  // The port answered hello as another board (`newcomer`, a different serial): the link has
  // retired with `why`, which names both serials. info() is still the known board's.
  virtual void on_other_board(const proto::Info& newcomer, const std::string& why) = 0;

 protected:
  ~LinkObserver() = default;
};

class BoardLink {
 public:
  using Encoder = std::function<proto::Status(uint32_t session, uint32_t seq,
                                              proto::EncodedFrame& out)>;
  using Callback = std::function<void(Response)>;

  BoardLink(asio::io_context& io, LinkOptions options, LinkObserver& observer);
  ~BoardLink();
  BoardLink(const BoardLink&) = delete;
  BoardLink& operator=(const BoardLink&) = delete;

  // Opens the port (or schedules retries) and opens a session.
  void start();
  // Closes the port; every queued request completes with Outcome::stopped.
  void stop();
  // For good, without a shutdown: closes the port and never reopens it, every request (queued
  // or later) completes with Outcome::offline and `why`, the state stays offline with `why` as
  // last_error(). stop() still ends it.
  void retire(const std::string& why);
  bool retired() const { return retired_; }

  LinkState state() const { return state_; }
  bool online() const { return state_ == LinkState::online; }
  bool has_info() const { return has_info_; }
  const proto::Info& info() const { return info_; }
  uint32_t session() const { return session_; }
  const LinkStats& stats() const { return stats_; }
  const LinkOptions& options() const { return options_; }
  const std::string& path() const { return options_.path; }
  // The attempts a request of `bytes` (request and reply) gets before the board is offline.
  int attempts_for(size_t bytes) const;
  // The chance that one attempt of `bytes` bytes is lost, from the measured byte loss.
  double attempt_loss(size_t bytes) const;
  // Attempts lost or frames damaged lately: a request then gets lossy_budget before offline.
  bool lossy() const { return estimator_.lossy(); }
  // The reply timeout in use now (from the last byte sent).
  Millis reply_timeout_now() const;
  // Why the link is not online (last port error, or the unanswered request).
  const std::string& last_error() const { return last_error_; }

  // Queues a request. Completes with Outcome::offline / closed at once (posted) when the board is
  // not online.
  void request(proto::MsgType type, Encoder encode, Callback done);

  template <class Req>
  void request(const Req& req, Callback done) {
    request(
        Req::kType,
        [req](uint32_t session, uint32_t seq, proto::EncodedFrame& out) {
          return proto::encode_request(req, session, seq, out);
        },
        std::move(done));
  }

  // The same as an Asio asynchronous operation (e.g. co_await link.async_request(r, use_awaitable)).
  template <class Req, class Token>
  auto async_request(const Req& req, Token&& token) {
    return asio::async_initiate<Token, void(Response)>(
        [this, req](auto handler) {
          // Asio handlers may be move-only; std::function needs a copyable callable.
          auto shared = std::make_shared<std::decay_t<decltype(handler)>>(std::move(handler));
          request(req, [shared](Response r) { std::move (*shared)(std::move(r)); });
        },
        token);
  }

 private:
  struct Pending {
    proto::MsgType type{};
    Encoder encode;
    Callback done;
    bool internal = false;  // hello and ping: never fail the user's requests
    bool resessioned = false;
    std::chrono::steady_clock::time_point first_try{};
  };
  struct InFlight {
    Pending pending;
    uint32_t seq = 0;
    uint32_t hello_session = 0;  // for hello: the session it proposes
    proto::EncodedFrame frame{};
    int attempts = 0;
    int max_attempts = 1;
    std::chrono::steady_clock::time_point sent_at{};   // of the last attempt
    std::chrono::steady_clock::time_point first_at{};  // of the first attempt
  };

  void open_port();
  void schedule_reopen();
  void port_lost(const std::string& why);
  void close_port();
  bool path_moved();
  void read_more();
  void note_damage(const proto::DecoderCounters& now);
  void on_frame(const proto::Frame& f);
  void on_reply(const proto::Frame& f);
  std::optional<Response> match_reply(const proto::Frame& f);
  bool retry_after_nack(proto::ErrorCode code);
  void requeue_front();
  void hold_for_busy_wait();
  void on_event_frame(const proto::Frame& f);

  void enqueue(Pending p, bool front);
  void send_next();
  void transmit();
  void on_reply_timeout(uint64_t token);
  bool may_resend(const InFlight& f) const;
  void finish(Response r);
  void complete(Pending& p, Response r);
  void fail_queue(Outcome o, const std::string& why);

  void measure(const InFlight& f, size_t reply_bytes);
  void send_hello();
  void on_hello(const Response& r, uint32_t proposed);
  void go_offline(const std::string& why);
  void set_state(LinkState s, const std::string& why);
  void arm_ping();
  void write(std::vector<uint8_t> bytes);
  void pump_writes();

  asio::io_context& io_;
  LinkOptions options_;
  LinkObserver& observer_;
  asio::serial_port port_;
  asio::steady_timer reply_timer_;
  asio::steady_timer reopen_timer_;
  asio::steady_timer hello_timer_;
  asio::steady_timer ping_timer_;
  uint64_t port_generation_ = 0;  // bumps at every open/close: stale handlers see a new value
  uint64_t opened_device_ = 0;    // st_rdev of the open port: what options_.path named then
  uint64_t timer_token_ = 0;      // bumps at every reply-timer arm
  LinkState state_ = LinkState::closed;
  std::string last_error_;
  bool stopping_ = false;
  bool retired_ = false;
  bool hello_pending_ = false;

  proto::FrameDecoder decoder_{};
  std::vector<uint8_t> rx_buf_;
  std::deque<std::vector<uint8_t>> writes_;
  bool writing_ = false;

  std::deque<Pending> queue_;
  std::optional<InFlight> current_;
  uint32_t session_ = proto::kNoSession;
  uint32_t seq_ = 0;
  bool has_info_ = false;
  proto::Info info_{};
  bool have_event_seq_ = false;
  uint32_t event_seq_ = 0;
  std::chrono::steady_clock::time_point last_answer_{};
  LinkStats stats_{};
  LinkEstimator estimator_;
  std::shared_ptr<bool> alive_;  // handlers posted by request() check it
};

// A random non-zero 32-bit session id.
uint32_t random_session_id();

}  // namespace ahrs::link
