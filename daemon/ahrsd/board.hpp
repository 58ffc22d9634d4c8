// One board as the daemon sees it: its link (daemon/link), what it said about itself, and the
// fan-out of its events to the operations that wait for them (streams, calibration progress,
// state changes). Operations are coroutines on the daemon's io_context; they talk to the board
// through call() and wait for events through the mailboxes they subscribe.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "ahrs/link/board_link.hpp"
#include "mailbox.hpp"

namespace ahrs::ahrsd {

namespace proto = ahrs::protocol;
using ojson = nlohmann::ordered_json;
using Millis = std::chrono::milliseconds;

class Board;

// Where a board reports what the daemon's clients may subscribe to.
class BoardSink {
 public:
  virtual void board_changed(const Board& board, const std::string& what) = 0;
  // The board's port answered as another board (a different serial): `board` has retired
  // (offline for good, reason naming both serials); the port is free for the newcomer.
  virtual void board_replaced(const Board& board, const proto::Info& newcomer) = 0;

 protected:
  ~BoardSink() = default;
};

using CalEvent = std::variant<proto::CalProgress, proto::CalResult>;

class Board final : public link::LinkObserver {
 public:
  Board(asio::io_context& io, link::LinkOptions options, BoardSink& sink, bool watched);
  ~Board();

  void start();
  void stop();

  // The serial number once the board answered, else the port path.
  std::string id() const;
  // True when `who` is this board's serial number or port path.
  bool matches(const std::string& who) const;
  const std::string& port() const { return link_.path(); }
  bool watched() const { return watched_; }
  bool online() const { return link_.online(); }
  // Its port now leads to another board: this one stays listed offline, for good.
  bool retired() const { return link_.retired(); }
  // Why the board is not online (the link's last error), empty when it is.
  std::string offline_reason() const { return online() ? std::string() : link_.last_error(); }
  // The code and message of an operation whose board's mailbox closed: the board retired
  // (board_offline, with why) or the daemon is shutting down.
  std::string gone_code() const { return retired() ? "board_offline" : "shutting_down"; }
  std::string gone_reason() const {
    return retired() ? link_.last_error() : std::string("the daemon is shutting down");
  }
  link::LinkState state() const { return link_.state(); }
  const link::BoardLink& link() const { return link_; }
  const proto::Info& info() const { return link_.info(); }
  bool has_info() const { return link_.has_info(); }

  // For `boards` and `info`: identity, state, link counters.
  ojson describe() const;

  // One request. Fails fast (offline, closed) when the board is not online.
  template <class Req>
  asio::awaitable<link::Response> call(const Req& req) {
    co_return co_await link_.async_request(req, asio::use_awaitable);
  }
  // The same, but when the board goes offline or its port away during the request, waits up to
  // `patience` for it to come back and sends the request again as a new one (up to 5 times).
  // For requests whose repetition does no harm (reads, store, erase, set).
  template <class Req>
  asio::awaitable<link::Response> call_patiently(const Req& req, Millis patience) {
    link::Response r;
    for (int round = 0; round < 5; ++round) {
      r = co_await link_.async_request(req, asio::use_awaitable);
      if (r.outcome != link::Outcome::offline && r.outcome != link::Outcome::closed) break;
      if (!co_await wait_online(patience)) break;
    }
    co_return r;
  }

  // Waits until the board is online (true) or timeout / shutdown (false).
  asio::awaitable<bool> wait_online(Millis timeout);

  // A stream subscription: the samples arrive in its mailbox while it lives; the stream is
  // released when it ends, however the operation ends.
  template <class T>
  class Subscription {
   public:
    Subscription(Board& b, std::shared_ptr<Mailbox<T>> m) : b_(&b), m_(std::move(m)) {}
    Subscription(Subscription&& o) noexcept : b_(o.b_), m_(std::move(o.m_)) { o.m_.reset(); }
    Subscription(const Subscription&) = delete;
    Subscription& operator=(const Subscription&) = delete;
    Subscription& operator=(Subscription&&) = delete;
    ~Subscription() {
      if (m_) b_->release(m_);
    }
    Mailbox<T>* operator->() const { return m_.get(); }
    const std::shared_ptr<Mailbox<T>>& mailbox() const { return m_; }

   private:
    Board* b_;
    std::shared_ptr<Mailbox<T>> m_;
  };

  // Raw samples / heading samples. The stream is enabled on the board for the first subscriber
  // (with its divider; later ones must ask for the same) and disabled after the last. Throws
  // ahrs::Error.
  asio::awaitable<Subscription<proto::RawSample>> subscribe_raw(uint16_t divider);
  struct HeadingOptions {
    uint16_t divider = 1;
    proto::HeadingReference reference = proto::HeadingReference::magnetic;
    float declination_deg = 0.0f;
    bool operator==(const HeadingOptions&) const = default;
  };
  asio::awaitable<Subscription<proto::HeadingSample>> subscribe_heading(HeadingOptions options);

  // cal_progress and cal_result events while the mailbox lives.
  std::shared_ptr<Mailbox<CalEvent>> watch_calibration();

  // One run (calibration, verification, swing) at a time per board: claim() holds the board for
  // it until the Claim ends, however the run ends; busy_with() says what holds it. Throws
  // an ahrs::Error, code board_busy, while another run holds the board.
  class Claim {
   public:
    explicit Claim(Board& b) : b_(b) {}
    Claim(const Claim&) = delete;
    Claim& operator=(const Claim&) = delete;
    ~Claim() { b_.set_busy(""); }

   private:
    Board& b_;
  };
  [[nodiscard]] Claim claim(std::string what);
  bool busy() const { return !busy_with_.empty(); }
  const std::string& busy_with() const { return busy_with_; }
  // A cancel asked for the run that keeps the board busy (`cancel`, a client gone): the run
  // looks at it between its steps and ends "cancelled" with this reason.
  void request_cancel(std::string why) { cancel_reason_ = why.empty() ? "cancelled" : std::move(why); }
  bool cancel_requested() const { return !cancel_reason_.empty(); }
  const std::string& cancel_reason() const { return cancel_reason_; }

  uint64_t bad_events() const { return bad_events_; }

  // LinkObserver.
  void on_link_state(link::LinkState state, const std::string& why) override;
  void on_session(const proto::Info& info, bool rebooted) override;
  void on_event(const proto::Frame& frame) override;
  void on_other_board(const proto::Info& newcomer, const std::string& why) override;

  // Event handlers for proto::dispatch (public for it only).
  void operator()(const proto::RawSample& m, const proto::FrameHeader&);
  void operator()(const proto::HeadingSample& m, const proto::FrameHeader&);
  void operator()(const proto::CalProgress& m, const proto::FrameHeader&);
  void operator()(const proto::CalResult& m, const proto::FrameHeader&);
  void operator()(const proto::Log& m, const proto::FrameHeader&);
  template <class M>
  void operator()(const M&, const proto::FrameHeader&) {
    ++unexpected_events_;
  }

 private:
  void set_busy(std::string what) {
    busy_with_ = std::move(what);
    cancel_reason_.clear();
  }
  void release(const std::shared_ptr<Mailbox<proto::RawSample>>& m);
  void release(const std::shared_ptr<Mailbox<proto::HeadingSample>>& m);
  template <class T>
  static void prune(std::vector<std::weak_ptr<Mailbox<T>>>& v);
  void enable_streams();
  void close_subscribers();
  void send_stream_request(bool raw, bool enable);

  asio::io_context& io_;
  link::BoardLink link_;
  BoardSink& sink_;
  bool watched_;
  bool stopped_ = false;
  std::string busy_with_;
  std::string cancel_reason_;
  uint64_t bad_events_ = 0;
  uint64_t unexpected_events_ = 0;

  std::vector<std::weak_ptr<Mailbox<proto::RawSample>>> raw_subs_;
  uint16_t raw_divider_ = 1;
  std::vector<std::weak_ptr<Mailbox<proto::HeadingSample>>> heading_subs_;
  HeadingOptions heading_options_{};
  std::vector<std::weak_ptr<Mailbox<CalEvent>>> cal_watchers_;
  std::vector<std::weak_ptr<Mailbox<int>>> state_watchers_;
};

}  // namespace ahrs::ahrsd
