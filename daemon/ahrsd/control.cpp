#include "control.hpp"

#include <spdlog/spdlog.h>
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
  } catch (const CommandError& e) {
    reply = error_reply(id, e.code(), e.what());
  } catch (const std::exception& e) {
    spdlog::error("command {}: {}", ctx->command(), e.what());
    reply = error_reply(id, "internal", std::string("internal error: ") + e.what());
  }
  if (auto c = conn.lock()) c->send(reply);
}

}  // namespace

// --- Connection ---------------------------------------------------------------------------

Connection::Connection(stream::socket socket, Daemon& daemon, size_t max_line)
    : socket_(std::move(socket)), daemon_(daemon), max_line_(max_line) {}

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
  out_.clear();
  queued_ = 0;
}

asio::awaitable<void> Connection::read_loop() {
  auto self = shared_from_this();
  std::string line;
  bool discarding = false;  // inside an oversize request: drop bytes up to its newline
  char buf[8192];
  while (!closed_) {
    error_code ec;
    const size_t n =
        co_await socket_.async_read_some(asio::buffer(buf), asio::redirect_error(asio::use_awaitable, ec));
    if (ec) break;
    for (size_t i = 0; i < n; ++i) {
      const char c = buf[i];
      if (c == '\n') {
        if (!discarding) handle_line(line);
        discarding = false;
        line.clear();
        continue;
      }
      if (discarding) continue;
      if (line.size() >= max_line_) {
        send(error_reply(nullptr, "oversize",
                         "request longer than " + std::to_string(max_line_) +
                             " bytes: dropped up to its newline"));
        discarding = true;
        line.clear();
        continue;
      }
      line.push_back(c);
    }
  }
  close();
}

void Connection::handle_line(const std::string& raw) {
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.find_first_not_of(" \t") == std::string::npos) return;  // blank line
  nlohmann::json req;
  try {
    req = nlohmann::json::parse(line);
  } catch (const nlohmann::json::parse_error& e) {
    send(error_reply(nullptr, "bad_request", std::string("not valid JSON: ") + e.what()));
    return;
  }
  if (!req.is_object()) {
    send(error_reply(nullptr, "bad_request", "a request is a JSON object"));
    return;
  }
  ojson id = nullptr;
  if (auto it = req.find("id"); it != req.end()) {
    if (!(it->is_number_integer() || it->is_string())) {
      send(error_reply(nullptr, "bad_request", "field id: expected an integer or a string"));
      return;
    }
    id = ojson(*it);
  } else {
    send(error_reply(nullptr, "bad_request", "field id: missing"));
    return;
  }
  auto cmd = req.find("cmd");
  if (cmd == req.end() || !cmd->is_string()) {
    send(error_reply(id, "bad_request", "field cmd: missing or not a string"));
    return;
  }
  const auto& table = command_table();
  const auto fn = table.find(cmd->get<std::string>());
  if (fn == table.end()) {
    send(error_reply(id, "unknown_command", "unknown command '" + cmd->get<std::string>() + "'"));
    return;
  }
  if (daemon_.stopping()) {
    send(error_reply(id, "shutting_down", "ahrsd is shutting down"));
    return;
  }
  auto ctx = std::make_shared<CommandContext>(daemon_, weak_from_this(), id, std::move(req));
  asio::co_spawn(socket_.get_executor(), run_command(fn->second, ctx, id, weak_from_this()),
                 asio::detached);
}

void Connection::send(const ojson& message) {
  if (closed_) return;
  std::string text = message.dump(-1, ' ', false, ojson::error_handler_t::replace);
  text.push_back('\n');
  queued_ += text.size();
  if (queued_ > kMaxQueued) {
    spdlog::warn("control: a client does not read its replies: disconnected");
    close();
    return;
  }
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
                      self->queued_ -= self->out_.front().size();
                      self->out_.pop_front();
                      if (self->out_.empty() && self->draining_) return self->close();
                      self->pump();
                    });
}

// --- Server -------------------------------------------------------------------------------

ControlServer::ControlServer(asio::io_context& io, Daemon& daemon, std::string path,
                             size_t max_line)
    : io_(io), daemon_(daemon), path_(std::move(path)), max_line_(max_line), acceptor_(io) {}

ControlServer::~ControlServer() { stop(); }

void ControlServer::start() {
  auto fail = [&](const std::string& why) {
    throw std::runtime_error("control socket " + path_ + ": " + why);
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
  if (!ec) acceptor_.bind(stream::endpoint(path_), ec);
  if (ec) fail(ec.message());
  bound_ = true;
  if (::chmod(path_.c_str(), 0660) != 0) fail("chmod 0660 failed");
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) fail(ec.message());
  asio::co_spawn(io_, accept_loop(), asio::detached);
}

asio::awaitable<void> ControlServer::accept_loop() {
  while (acceptor_.is_open()) {
    error_code ec;
    stream::socket s = co_await acceptor_.async_accept(asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      if (!acceptor_.is_open()) break;
      spdlog::warn("control: accept failed: {}", ec.message());
      continue;
    }
    for (auto it = connections_.begin(); it != connections_.end();)
      it = (*it)->closed() ? connections_.erase(it) : std::next(it);
    auto c = std::make_shared<Connection>(std::move(s), daemon_, max_line_);
    connections_.insert(c);
    c->start();
  }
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
