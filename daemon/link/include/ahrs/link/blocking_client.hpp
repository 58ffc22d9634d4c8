// The board link for a program that does one thing at a time (a bench, a test driving a QEMU
// image): the daemon's BoardLink, the project's one implementation of PROTOCOL.md section 8
// (sessions, retries, offline judgement, the reply timeout it measures), on an io_context of
// its own that runs only inside this class's calls. Events are queued until asked for. Every
// failure is an ahrs::Error (Fault::link; a nack has the code "nack") naming the request and what
// the board or the link said.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ahrs/error.hpp"

#include "ahrs/link/board_link.hpp"

namespace ahrs::link {

// An event frame as it arrived (valid CRC and header; decode it with frame()).
struct Event {
  proto::FrameHeader header{};
  std::vector<uint8_t> payload;
  [[nodiscard]] proto::Frame frame() const;
};

class BlockingClient final : private LinkObserver {
 public:
  // Events dropped, oldest first, once this many wait unread (a stream nobody reads).
  static constexpr size_t kMaxQueued = 100000;

  // Opens the port (options.path) and starts opening a session; nothing waits yet.
  explicit BlockingClient(LinkOptions options, size_t max_queued = kMaxQueued);
  ~BlockingClient();
  BlockingClient(const BlockingClient&) = delete;
  BlockingClient& operator=(const BlockingClient&) = delete;

  // Waits until the board has answered hello (the link sends one every hello_interval while it
  // does not) and returns its info. ahrs::Error after timeout_s, with the link's last error, or
  // at once when the port answers as another board than the one this client has known.
  const proto::Info& connect(double timeout_s = 20.0);

  // One request, waited for: whatever it completed with (reply, nack, offline, ...).
  template <class Req>
  Response request(const Req& req) {
    // Shared with the completion: it must stay valid should a handler throw and leave this
    // call with the request still queued.
    auto done = std::make_shared<std::optional<Response>>();
    link_.request(req, [done](Response r) { *done = std::move(r); });
    run_until([&done] { return done->has_value(); });
    if (!*done) throw Error(Fault::link, std::string(Req::kName) + ": the link stopped");
    return std::move(**done);
  }
  // The reply, decoded; ahrs::Error on a nack (its code, offset and detail) or no reply.
  template <class Req, class Rep>
  Rep get(const Req& req) {
    const Response r = request(req);
    if (r.outcome == Outcome::nack) throw Error(Fault::link, nack_text(Req::kName, r.nack), "nack");
    Rep out{};
    std::string why;
    if (!r.decode(out, &why)) throw Error(Fault::link, std::string(Req::kName) + ": " + why);
    return out;
  }
  // A request answered by ack: its value.
  template <class Req>
  uint32_t command(const Req& req) {
    return get<Req, proto::Ack>(req).value;
  }

  // The first queued or arriving event of type E within timeout_s, removed from the queue
  // (other events stay queued); false on timeout. ahrs::Error when it does not decode.
  template <class E>
  bool wait_event(E& out, double timeout_s) {
    const auto until = Clock::now() + seconds(timeout_s);
    size_t seen = 0;  // events_[0, seen) are not E: each handler only appends (or drops the oldest)
    uint64_t dropped = dropped_;
    for (;;) {
      const uint64_t gone = dropped_ - dropped;
      dropped = dropped_;
      seen = gone < seen ? seen - static_cast<size_t>(gone) : 0;
      for (; seen < events_.size(); ++seen) {
        const auto it = events_.begin() + static_cast<std::ptrdiff_t>(seen);
        if (!proto::frame_is<E>(it->header)) continue;
        const bool ok = proto::decode_message(it->frame(), out) == proto::Status::ok;
        events_.erase(it);
        if (!ok) throw Error(Fault::link, std::string(E::kName) + ": the event does not decode");
        return true;
      }
      if (Clock::now() >= until || !run_one_until(until)) return false;
    }
  }
  // The first queued or arriving event of any type within timeout_s, removed; false on timeout.
  bool next_event(Event& out, double timeout_s);
  // Runs the link for timeout_s (events are queued, pings and retries go on).
  void pump(double timeout_s);
  // Removes and returns every queued event.
  std::deque<Event> take_events();

  [[nodiscard]] BoardLink& link() { return link_; }
  [[nodiscard]] const BoardLink& link() const { return link_; }
  [[nodiscard]] const LinkStats& stats() const { return link_.stats(); }
  // Events dropped because the queue was full (see kMaxQueued).
  [[nodiscard]] uint64_t dropped_events() const { return dropped_; }

 private:
  using Clock = std::chrono::steady_clock;
  static Clock::duration seconds(double s);
  static std::string nack_text(const char* request, const proto::Nack& n);

  // Runs handlers until done() or the io_context has nothing left to run.
  template <class Done>
  void run_until(Done done) {
    io_.restart();
    while (!done() && io_.run_one() > 0) {
    }
  }
  // Runs one handler, waiting at most until `until`; false when none ran.
  bool run_one_until(Clock::time_point until);

  void on_link_state(LinkState state, const std::string& why) override;
  void on_session(const proto::Info& info, bool rebooted) override;
  void on_event(const proto::Frame& frame) override;
  void on_other_board(const proto::Info& newcomer, const std::string& why) override;

  asio::io_context io_;
  BoardLink link_;
  std::deque<Event> events_;
  size_t max_queued_;
  uint64_t dropped_ = 0;
  std::string other_board_;  // why the link retired, when another board answered
};

}  // namespace ahrs::link
