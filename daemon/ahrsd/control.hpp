// The control interface (daemon/CONTROL.md): a Unix-domain stream socket, mode 0660, speaking
// newline-delimited JSON. Each connection reads request lines, runs each request as its own
// coroutine (so a long calibration does not hold up a ping on the same connection) and writes
// replies and events in order through one write queue. A malformed or oversize request gets an
// error reply; the connection and the daemon carry on.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace ahrs::ahrsd {

namespace asio = boost::asio;
using ojson = nlohmann::ordered_json;
class Daemon;

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(asio::local::stream_protocol::socket socket, Daemon& daemon, size_t max_line);
  void start();
  void close();
  // Closes once every queued reply is written (shutdown: the last replies still arrive).
  void close_after_flush();
  bool closed() const { return closed_; }
  // Queues one JSON line. Dropped when closed; a client that lets more than kMaxQueued bytes
  // pile up is disconnected (it would otherwise hold the daemon's memory).
  void send(const ojson& message);
  bool subscribed() const { return subscribed_; }
  void set_subscribed(bool on) { subscribed_ = on; }

  static constexpr size_t kMaxQueued = 32u << 20;

 private:
  asio::awaitable<void> read_loop();
  void handle_line(const std::string& line);
  void pump();

  asio::local::stream_protocol::socket socket_;
  Daemon& daemon_;
  size_t max_line_;
  std::deque<std::string> out_;
  size_t queued_ = 0;
  bool writing_ = false;
  bool closed_ = false;
  bool draining_ = false;
  bool subscribed_ = false;
};

class ControlServer {
 public:
  ControlServer(asio::io_context& io, Daemon& daemon, std::string path, size_t max_line);
  ~ControlServer();
  // Binds the socket (a stale socket file is replaced; a live daemon on it is an error) with
  // mode 0660. Throws std::runtime_error "control socket PATH: reason".
  void start();
  // Shutdown, first step: no new connections, the socket file removed.
  void stop_accepting();
  // Last step: every connection closed once its replies are written.
  void drain();
  // At once: everything closed.
  void stop();
  void broadcast(const ojson& event);
  const std::string& path() const { return path_; }

 private:
  asio::awaitable<void> accept_loop();

  asio::io_context& io_;
  Daemon& daemon_;
  std::string path_;
  size_t max_line_;
  asio::local::stream_protocol::acceptor acceptor_;
  std::set<std::shared_ptr<Connection>> connections_;
  bool bound_ = false;
};

}  // namespace ahrs::ahrsd
