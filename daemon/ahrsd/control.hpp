// The control interface (daemon/CONTROL.md): a Unix-domain stream socket, mode 0660, speaking
// newline-delimited JSON. Each connection reads request lines, runs each request as its own
// coroutine (so a long calibration does not hold up a ping on the same connection) and writes
// replies and events in order through one write queue. A malformed or oversize request gets an
// error reply; the connection and the daemon carry on. Whatever a client sends, each request
// gets a reply or the connection is closed with the reason in the log, and its descriptor is
// released. A client that half-closes (shuts down its writing side) still gets the replies to
// what it sent. Memory is bounded: per connection, over all connections, and in their number.
#pragma once
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange

#include <boost/asio/awaitable.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstddef>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace ahrs::ahrsd {

namespace asio = boost::asio;
using ojson = nlohmann::ordered_json;
class Daemon;
class ControlServer;

// The limits of the control server (DaemonOptions fills them from the command line).
struct ControlLimits {
  size_t max_line = 65536;          // longest request line
  size_t max_clients = 64;          // connections at once; one more is refused with a message
  size_t client_queue = 4u << 20;   // bytes queued for one client that does not read
  size_t total_queue = 32u << 20;   // bytes queued for all clients together
};

class Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(asio::local::stream_protocol::socket socket, Daemon& daemon, ControlServer& server);
  void start();
  void close();
  // Closes once every queued reply is written (shutdown: the last replies still arrive).
  void close_after_flush();
  bool closed() const { return closed_; }
  // Closes and says why in the log (the peer's descriptor number names the connection).
  void close_because(const std::string& why);
  // Queues one JSON line. Dropped when closed; a client that lets more than the per-client
  // limit pile up is disconnected (it would otherwise hold the daemon's memory).
  void send(const ojson& message);
  // The same for a message already written as one line of JSON (without its newline).
  void send_line(std::string line);
  bool subscribed() const { return subscribed_; }
  void set_subscribed(bool on) { subscribed_ = on; }
  size_t queued() const { return queued_; }
  // A request of this connection ended (its reply is queued).
  void request_ended();

 private:
  asio::awaitable<void> read_loop();
  void read_bytes(const char* data, size_t n, std::string& line, bool& discarding);
  void handle_line(const std::string& line);
  void pump();
  void finish_if_done();
  void watch_hangup();

  asio::local::stream_protocol::socket socket_;
  Daemon& daemon_;
  ControlServer& server_;
  asio::steady_timer hangup_timer_;
  std::deque<std::string> out_;
  size_t queued_ = 0;
  size_t pending_ = 0;  // requests running
  int fd_ = -1;         // for the log, once closed
  bool writing_ = false;
  bool closed_ = false;
  bool draining_ = false;
  bool read_closed_ = false;  // the client shut down its writing side
  bool subscribed_ = false;
};

class ControlServer {
 public:
  ControlServer(asio::io_context& io, Daemon& daemon, std::string path, ControlLimits limits);
  ~ControlServer();
  // Binds the socket (a stale socket file is replaced; a live daemon on it is an error) with
  // mode 0660. Throws ahrs::Error (io) "control socket PATH: reason".
  void start();
  // Shutdown, first step: no new connections, the socket file removed.
  void stop_accepting();
  // Last step: every connection closed once its replies are written.
  void drain();
  // At once: everything closed.
  void stop();
  void broadcast(const ojson& event);
  const std::string& path() const { return path_; }
  const ControlLimits& limits() const { return limits_; }

  // The bytes queued for every client together; reserve() makes room for `bytes` more by
  // disconnecting the clients with the longest queues (never `asking`) and returns false when
  // `asking` itself must go.
  bool reserve(const Connection& asking, size_t bytes);
  void queued_changed(ptrdiff_t delta) { total_queued_ += static_cast<size_t>(delta); }
  size_t total_queued() const { return total_queued_; }

 private:
  asio::awaitable<void> accept_loop();
  void refuse(asio::local::stream_protocol::socket& s);
  void prune();

  asio::io_context& io_;
  Daemon& daemon_;
  std::string path_;
  ControlLimits limits_;
  size_t total_queued_ = 0;
  asio::local::stream_protocol::acceptor acceptor_;
  std::set<std::shared_ptr<Connection>> connections_;
  bool bound_ = false;
};

}  // namespace ahrs::ahrsd
