// The daemon: the boards (one per port, from --port and, with --watch, from the USB ports
// plugged in), the control server, the records, a worker pool for long computations, and the
// orderly shutdown. One io_context, one thread for everything but the worker pool.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "board.hpp"
#include "options.hpp"
#include "records.hpp"

namespace ahrs::ahrsd {

class ControlServer;

// A swing waiting at a prompt, for swing_continue to find by its board (cmd_swing.cpp).
struct SwingPrompt {
  std::string token;
  bool waiting = false;
  bool continued = false;
  size_t index = 0;
  double target = 0;
};

class Daemon final : public BoardSink {
 public:
  Daemon(asio::io_context& io, DaemonOptions options);
  ~Daemon();

  // Opens the records, the control socket and the boards. Throws ahrs::Error naming what failed.
  void start();
  // Stops accepting, stops the boards (their pending requests fail), closes the connections.
  // The io_context then runs out of work and returns.
  void shutdown(const std::string& why);
  // After shutdown, once no operation runs: closes the connections when their last replies
  // are written.
  void finish_shutdown();
  bool stopping() const { return stopping_; }
  // Control requests being served (shutdown waits for them to end).
  int operations() const { return operations_; }
  void operation_started() { ++operations_; }
  void operation_ended() { --operations_; }

  asio::io_context& io() { return io_; }
  const DaemonOptions& options() const { return options_; }
  Records& records() { return *records_; }
  // The swings running, by board id: the one a swing_continue answers.
  std::map<std::string, std::weak_ptr<SwingPrompt>>& swing_prompts() { return swing_prompts_; }

  const std::vector<std::shared_ptr<Board>>& boards() const { return boards_; }
  // The board named by id (serial or port), or the only board when id is empty; a retired
  // board (its port led to another board) is found by its serial only. Throws
  // an ahrs::Error, code no_board / board_not_found / ambiguous_board.
  std::shared_ptr<Board> select(const std::optional<std::string>& id) const;

  // Runs f() on the worker pool and resumes on the io_context with its result (or exception).
  // f is taken by reference and must outlive the co_await (a named local of the caller).
  template <class R, class F>
  asio::awaitable<R> compute(const F& f) {
    std::optional<R> result;
    std::exception_ptr error;
    co_await asio::async_initiate<const asio::use_awaitable_t<>&, void()>(
        [&](auto handler) {
          auto h = std::make_shared<decltype(handler)>(std::move(handler));
          // The guard keeps io_context::run() from returning while the job runs, so the
          // coroutine always resumes (and ends) on the io thread.
          auto work = std::make_shared<asio::executor_work_guard<asio::io_context::executor_type>>(
              io_.get_executor());
          asio::post(*pool_, [&, h, work, this]() {
            try {
              result.emplace(f());
            } catch (...) {
              error = std::current_exception();
            }
            asio::post(io_, [h, work]() {
              std::move (*h)();
              work->reset();
            });
          });
        },
        asio::use_awaitable);
    if (error) std::rethrow_exception(error);
    co_return std::move(*result);
  }

  // BoardSink: pushed to the connections that subscribed.
  void board_changed(const Board& board, const std::string& what) override;
  void board_replaced(const Board& board, const proto::Info& newcomer) override;

 private:
  std::shared_ptr<Board> add_board(const std::string& path, bool watched);
  link::LinkOptions link_options(const std::string& path) const;
  void poll_ports();
  void share_with_socket_group();

  asio::io_context& io_;
  std::map<std::string, std::weak_ptr<SwingPrompt>> swing_prompts_;
  DaemonOptions options_;
  std::unique_ptr<Records> records_;
  std::unique_ptr<ControlServer> control_;
  std::unique_ptr<asio::thread_pool> pool_;
  std::vector<std::shared_ptr<Board>> boards_;
  asio::steady_timer watch_timer_;
  bool stopping_ = false;
  int operations_ = 0;
};

}  // namespace ahrs::ahrsd
