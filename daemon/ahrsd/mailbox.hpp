// A queue a coroutine can wait on with a timeout: what the daemon's operations use to receive
// board events (samples, calibration progress, state changes) pushed by callbacks on the same
// io_context thread. close() wakes every waiter for good (shutdown, board removed).
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <chrono>
#include <deque>
#include <optional>

namespace ahrs::ahrsd {

namespace asio = boost::asio;

template <class T>
class Mailbox {
 public:
  explicit Mailbox(asio::any_io_executor ex, size_t limit = 100000) : timer_(ex), limit_(limit) {}

  // Drops the item (and counts it) when limit items are already waiting.
  void push(T v) {
    if (closed_) return;
    if (queue_.size() >= limit_) {
      ++overflowed_;
      return;
    }
    queue_.push_back(std::move(v));
    timer_.cancel();
  }
  void close() {
    closed_ = true;
    timer_.cancel();
  }
  bool closed() const { return closed_; }
  size_t overflowed() const { return overflowed_; }
  size_t size() const { return queue_.size(); }

  // The next item; nullopt after timeout, or at once when closed and empty.
  asio::awaitable<std::optional<T>> pop(std::chrono::steady_clock::duration timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (queue_.empty() && !closed_ && std::chrono::steady_clock::now() < deadline) {
      timer_.expires_at(deadline);
      boost::system::error_code ec;
      co_await timer_.async_wait(asio::redirect_error(asio::use_awaitable, ec));
    }
    if (queue_.empty()) co_return std::nullopt;
    T v = std::move(queue_.front());
    queue_.pop_front();
    co_return v;
  }

 private:
  asio::steady_timer timer_;
  std::deque<T> queue_;
  size_t limit_;
  size_t overflowed_ = 0;
  bool closed_ = false;
};

}  // namespace ahrs::ahrsd
