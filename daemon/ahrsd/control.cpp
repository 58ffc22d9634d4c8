#include "control.hpp"

#include <spdlog/spdlog.h>
#include <malloc.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <filesystem>
#include <stdexcept>

#include "commands.hpp"
#include "daemon.hpp"
#include "request.hpp"

namespace ahrs::ahrsd {

using boost::system::error_code;
using stream = asio::local::stream_protocol;

namespace {

ojson error_reply(const ojson& id, const std::string& code, const std::string& message) {
  return ojson{{"id", id}, {"ok", false}, {"error", {{"code", code}, {"message", message}}}};
}

asio::awaitable<void> run_command(CommandFn fn, std::shared_ptr<CommandContext> ctx, ojson id,
                                  std::weak_ptr<Connection> conn) {
  struct Count {
    Daemon& d;
    explicit Count(Daemon& daemon) : d(daemon) { d.operation_started(); }
    ~Count() { d.operation_ended(); }
  } count(ctx->daemon);
  ojson reply;
  try {
    ojson result = co_await fn(*ctx);
    reply = ojson{{"id", id}, {"ok", true}, {"result", std::move(result)}};
  } catch (const Error& e) {
    // An error with a code is the command's answer; one without came from below it (a record
    // that cannot be written, a bug) and goes to the log as well.
    if (e.code().empty()) spdlog::error("command {}: {}", ctx->command(), e.what());
    const bool bug = e.code().empty() && e.fault() == Fault::internal;
    reply = error_reply(id, e.code().empty() ? std::string(control::code_of(e.fault())) : e.code(),
                        (bug ? "internal error: " : "") + std::string(e.what()));
  } catch (const std::exception& e) {
    spdlog::error("command {}: {}", ctx->command(), e.what());
    reply = error_reply(id, "internal", std::string("internal error: ") + e.what());
  }
  if (auto c = conn.lock()) {
    c->send(reply);
    c->request_ended();
  }
}

}  // namespace

// --- Connection ---------------------------------------------------------------------------

Connection::Connection(stream::socket socket, Daemon& daemon, ControlServer& server)
    : socket_(std::move(socket)),
      daemon_(daemon),
      server_(server),
      hangup_timer_(socket_.get_executor()),
      fd_(socket_.native_handle()) {}

void Connection::start() {
  asio::co_spawn(socket_.get_executor(),
                 [self = shared_from_this()]() { return self->read_loop(); }, asio::detached);
}

void Connection::close_after_flush() {
  draining_ = true;
  if (!writing_ && out_.empty()) close();
}

void Connection::close() {
  if (closed_) return;
  closed_ = true;
  error_code ec;
  socket_.shutdown(stream::socket::shutdown_both, ec);
  socket_.close(ec);
  hangup_timer_.cancel();
  const size_t held = queued_;
  out_.clear();
  out_.shrink_to_fit();
  server_.queued_changed(-static_cast<ptrdiff_t>(queued_));
  queued_ = 0;
  // A large queue leaves freed blocks that malloc keeps: give them back to the system.
  if (held > (1u << 20)) ::malloc_trim(0);
}

void Connection::close_because(const std::string& why) {
  if (closed_) return;
  spdlog::warn("control: connection {} closed: {}", fd_, why);
  close();
}

void Connection::request_ended() {
  if (pending_ > 0) --pending_;
  finish_if_done();
}

// After the client's half-close: closed once the last request has ended and its reply is out.
void Connection::finish_if_done() {
  if (read_closed_ && pending_ == 0 && !writing_ && out_.empty()) close();
}

// A half-closed client may still be there for its replies, or gone for good. The kernel tells
// the two apart by POLLHUP (both directions shut down); look every 200 ms while requests run,
// so an operation of a client that vanished sees client_gone().
void Connection::watch_hangup() {
  if (closed_) return;
  pollfd p{socket_.native_handle(), 0, 0};
  if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR)) != 0) return close();
  hangup_timer_.expires_after(std::chrono::milliseconds(200));
  hangup_timer_.async_wait([self = shared_from_this()](const error_code& ec) {
    if (!ec) self->watch_hangup();
  });
}

asio::awaitable<void> Connection::read_loop() {
  auto self = shared_from_this();
  std::string line;
  bool discarding = false;  // inside an oversize request: drop bytes up to its newline
  char buf[8192];
  try {
    while (!closed_) {
      error_code ec;
      const size_t n = co_await socket_.async_read_some(
          asio::buffer(buf), asio::redirect_error(asio::use_awaitable, ec));
      if (ec == asio::error::eof) {
        if (!line.empty() && !discarding) handle_line(line);  // a last request without newline
        read_closed_ = true;
        finish_if_done();
        watch_hangup();
        co_return;
      }
      if (ec) break;
      read_bytes(buf, n, line, discarding);
    }
  } catch (const std::exception& e) {
    close_because(std::string("unexpected error: ") + e.what());
  }
  close();
}

void Connection::read_bytes(const char* data, size_t n, std::string& line, bool& discarding) {
  const size_t max_line = server_.limits().max_line;
  for (size_t i = 0; i < n && !closed_; ++i) {
    const char c = data[i];
    if (c == '\n') {
      if (!discarding) handle_line(line);
      discarding = false;
      line.clear();
      continue;
    }
    if (discarding) continue;
    if (line.size() >= max_line) {
      send(error_reply(nullptr, "oversize",
                       "request longer than " + std::to_string(max_line) +
                           " bytes: dropped up to its newline"));
      discarding = true;
      line.clear();
      continue;
    }
    line.push_back(c);
  }
}

void Connection::handle_line(const std::string& raw) {
  ParsedRequest p = parse_request(raw);
  if (p.blank) return;
  if (!p.ok) {
    send(error_reply(p.id, p.error_code, p.error_message));
    return;
  }
  const ojson& id = p.id;
  const auto& table = command_table();
  const auto fn = table.find(p.cmd);
  if (fn == table.end()) {
    send(error_reply(id, "unknown_command", "unknown command '" + p.cmd + "'"));
    return;
  }
  if (daemon_.stopping()) {
    send(error_reply(id, "shutting_down", "ahrsd is shutting down"));
    return;
  }
  auto ctx = std::make_shared<CommandContext>(daemon_, weak_from_this(), id, std::move(p.request));
  ++pending_;
  asio::co_spawn(socket_.get_executor(), run_command(fn->second, ctx, id, weak_from_this()),
                 asio::detached);
}

void Connection::send(const ojson& message) {
  if (closed_) return;
  send_line(message.dump(-1, ' ', false, ojson::error_handler_t::replace));
}

void Connection::send_line(std::string text) {
  if (closed_) return;
  text.push_back('\n');
  const size_t limit = server_.limits().client_queue;
  if (queued_ + text.size() > limit)
    return close_because("the client does not read its replies (over " +
                         std::to_string(limit) + " bytes queued)");
  if (!server_.reserve(*this, text.size()))
    return close_because("the clients together do not read their replies (over " +
                         std::to_string(server_.limits().total_queue) +
                         " bytes queued), this one has the longest queue");
  queued_ += text.size();
  server_.queued_changed(static_cast<ptrdiff_t>(text.size()));
  out_.push_back(std::move(text));
  pump();
}

void Connection::pump() {
  if (writing_ || out_.empty() || closed_) return;
  writing_ = true;
  asio::async_write(socket_, asio::buffer(out_.front()),
                    [self = shared_from_this()](const error_code& ec, size_t) {
                      self->writing_ = false;
                      if (self->closed_) return;
                      if (ec) {
                        self->close();
                        return;
                      }
                      const size_t done = self->out_.front().size();
                      self->queued_ -= done;
                      self->server_.queued_changed(-static_cast<ptrdiff_t>(done));
                      self->out_.pop_front();
                      if (self->out_.empty() && self->draining_) return self->close();
                      self->finish_if_done();
                      self->pump();
                    });
}

// --- Server -------------------------------------------------------------------------------

ControlServer::ControlServer(asio::io_context& io, Daemon& daemon, std::string path,
                             ControlLimits limits)
    : io_(io), daemon_(daemon), path_(std::move(path)), limits_(limits), acceptor_(io) {}

ControlServer::~ControlServer() { stop(); }

void ControlServer::start() {
  auto fail = [&](const std::string& why) {
    throw Error(Fault::io, "control socket " + path_ + ": " + why);
  };
  if (path_.size() >= sizeof(sockaddr_un{}.sun_path)) fail("path too long for a Unix socket");
  std::error_code fec;
  const auto parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, fec);
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) fail("exists and is not a socket");
    stream::socket probe(io_);
    error_code ec;
    probe.connect(stream::endpoint(path_), ec);
    if (!ec) fail("another ahrsd is listening on it");
    ::unlink(path_.c_str());  // stale: left by a daemon that did not exit cleanly
  }
  error_code ec;
  acceptor_.open(stream(), ec);
  if (!ec) {
    // bind() creates the socket file with 0777 & ~umask: with this umask it is born 0660, never
    // wider for an instant. (The daemon is one thread here: no other file is being created.)
    const mode_t old = ::umask(0117);
    acceptor_.bind(stream::endpoint(path_), ec);
    ::umask(old);
  }
  if (ec) fail(ec.message());
  bound_ = true;
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) fail(ec.message());
  asio::co_spawn(io_, accept_loop(), asio::detached);
}

void ControlServer::prune() {
  for (auto it = connections_.begin(); it != connections_.end();)
    it = (*it)->closed() ? connections_.erase(it) : std::next(it);
}

// One connection too many: told why in one error line (a non-blocking write: a client that
// does not read gets nothing), then closed.
void ControlServer::refuse(stream::socket& s) {
  const std::string line =
      error_reply(nullptr, "too_many_clients",
                  "ahrsd serves at most " + std::to_string(limits_.max_clients) +
                      " clients at once (--max-clients): try again later")
          .dump() +
      "\n";
  [[maybe_unused]] const ssize_t n =
      ::send(s.native_handle(), line.data(), line.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  error_code ec;
  s.close(ec);
}

asio::awaitable<void> ControlServer::accept_loop() {
  asio::steady_timer backoff(io_);
  int delay_ms = 0;        // current back-off after accept errors, 0 when none
  uint64_t refused = 0;    // refused since the last logged refusal
  while (acceptor_.is_open()) {
    error_code ec;
    stream::socket s = co_await acceptor_.async_accept(asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      if (!acceptor_.is_open()) break;
      // Out of descriptors (or memory): the pending connection stays in the backlog and every
      // retry fails at once. Wait, doubling up to 1 s, instead of spinning; log once per episode.
      if (delay_ms == 0) spdlog::warn("control: accept failed: {}; backing off", ec.message());
      delay_ms = std::min(delay_ms == 0 ? 10 : delay_ms * 2, 1000);
      prune();
      backoff.expires_after(std::chrono::milliseconds(delay_ms));
      co_await backoff.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      continue;
    }
    if (delay_ms != 0) spdlog::info("control: accepting again");
    delay_ms = 0;
    prune();
    if (connections_.size() >= limits_.max_clients) {
      if (refused++ % 100 == 0)
        spdlog::warn("control: connection refused: {} clients already (--max-clients)",
                     connections_.size());
      refuse(s);
      continue;
    }
    auto c = std::make_shared<Connection>(std::move(s), daemon_, *this);
    connections_.insert(c);
    c->start();
  }
}

bool ControlServer::reserve(const Connection& asking, size_t bytes) {
  while (total_queued_ + bytes > limits_.total_queue) {
    Connection* longest = nullptr;
    for (const auto& c : connections_)
      if (!c->closed() && (longest == nullptr || c->queued() > longest->queued()))
        longest = c.get();
    if (longest == nullptr || longest == &asking || longest->queued() == 0) return false;
    longest->close_because("the clients together do not read their replies (over " +
                           std::to_string(limits_.total_queue) +
                           " bytes queued), this one has the longest queue");
  }
  return true;
}

void ControlServer::stop_accepting() {
  error_code ec;
  acceptor_.close(ec);
  if (bound_) {
    ::unlink(path_.c_str());
    bound_ = false;
  }
}

void ControlServer::drain() {
  stop_accepting();
  for (const auto& c : connections_) c->close_after_flush();
  connections_.clear();
}

void ControlServer::stop() {
  stop_accepting();
  for (const auto& c : connections_) c->close();
  connections_.clear();
}

void ControlServer::broadcast(const ojson& event) {
  for (const auto& c : connections_)
    if (c->subscribed() && !c->closed()) c->send(event);
}

}  // namespace ahrs::ahrsd
