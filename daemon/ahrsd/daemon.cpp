#include "daemon.hpp"

#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "ahrs/control_codes.hpp"
#include "ahrs/link/ports.hpp"
#include "control.hpp"
#include "stable_port.hpp"

namespace ahrs::ahrsd {

Daemon::Daemon(asio::io_context& io, DaemonOptions options)
    : io_(io), options_(std::move(options)), watch_timer_(io) {}

Daemon::~Daemon() {
  if (pool_) pool_->join();
}

link::LinkOptions Daemon::link_options(const std::string& path) const {
  link::LinkOptions o;
  o.path = path;
  o.baud = options_.baud;
  o.reply_timeout = Millis(options_.reply_timeout_ms);
  o.retries = static_cast<int>(options_.retries);
  return o;
}

void Daemon::start() {
  records_ = std::make_unique<Records>(options_.data_dir);
  if (const int n = records_->close_unfinished(
          "ahrsd stopped during the run (found unfinished when ahrsd started again)"))
    spdlog::warn("records: {} run(s) an earlier ahrsd left unfinished in the index are closed",
                 n);
  pool_ = std::make_unique<asio::thread_pool>(2);
  ControlLimits limits;
  limits.max_line = options_.max_request_bytes;
  limits.max_clients = options_.max_clients;
  limits.client_queue = options_.client_queue_kib << 10;
  limits.total_queue = options_.total_queue_kib << 10;
  control_ = std::make_unique<ControlServer>(io_, *this, options_.socket, limits);
  control_->start();
  share_with_socket_group();
  spdlog::info("ahrsd: control socket {}, data in {}", options_.socket, records_->data_dir());
  for (const std::string& p : options_.ports) add_board(p, false);
  if (options_.watch) poll_ports();
}

// The data directory belongs to the socket's group: whoever may use the socket may read the
// records (the umask set in main makes everything inside 0750/0640). When the socket's group
// is another one (a setgid runtime directory), the data directory takes it, with the setgid
// bit so that what is created inside inherits it. A directory the daemon does not own, it
// leaves alone (and says so when others can read it).
void Daemon::share_with_socket_group() {
  struct stat sock {}, dir {};
  const std::string& d = records_->data_dir();
  if (::stat(control_->path().c_str(), &sock) != 0 || ::stat(d.c_str(), &dir) != 0) return;
  if (dir.st_uid != ::geteuid()) {
    if ((dir.st_mode & 0007) != 0)
      spdlog::warn("data directory {} is readable by every local user (mode {:o})", d,
                   dir.st_mode & 07777);
    return;
  }
  mode_t mode = 0750;
  if (dir.st_gid != sock.st_gid) {
    if (::chown(d.c_str(), static_cast<uid_t>(-1), sock.st_gid) == 0)
      mode |= S_ISGID;
    else
      spdlog::warn("data directory {}: cannot give it the socket's group {}", d, sock.st_gid);
  } else {
    mode |= dir.st_mode & S_ISGID;
  }
  if (::chmod(d.c_str(), mode) != 0) spdlog::warn("data directory {}: chmod failed", d);
}

namespace {

// The entries of --watch-dir that lead to something (a link whose port is gone is stale): each
// is a board's port. A folder that does not exist has none.
std::vector<std::string> watch_dir_entries(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return out;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (fs::exists(it->path(), ec)) out.push_back(it->path().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::shared_ptr<Board> Daemon::add_board(const std::string& path, bool watched) {
  for (const auto& b : boards_)
    if (!b->retired() && same_port(b->port(), path)) return b;
  auto b = std::make_shared<Board>(io_, link_options(path), *this, watched);
  boards_.push_back(b);
  spdlog::info("board on {}{}: opening", path, watched ? " (plugged in)" : "");
  b->start();
  return b;
}

// --watch: libserialport's list of USB serial ports, every watch interval. A new port gets a
// board; a watched board whose port is gone from the list is dropped (its link is stopped, so
// the operations using it end with board_offline).
void Daemon::poll_ports() {
  if (stopping_) return;
  try {
    std::set<std::string> present;
    for (const link::PortInfo& p : link::list_ports()) {
      if (!p.usb) continue;
      const std::string name = stable_port_name(p.name);  // /dev/ahrs/SERIAL when linked
      present.insert(name);
      add_board(name, true);
    }
    for (const std::string& name : watch_dir_entries(options_.watch_dir)) {
      present.insert(name);
      add_board(name, true);
    }
    for (auto it = boards_.begin(); it != boards_.end();) {
      // By device, not name: a board first seen as /dev/ttyUSB0, before udev made its link,
      // is the same board once listed as /dev/ahrs/SERIAL.
      const bool listed = std::any_of(present.begin(), present.end(), [&](const std::string& n) {
        return same_port(n, (*it)->port());
      });
      if ((*it)->watched() && !listed) {
        spdlog::info("board {} on {}: port removed", (*it)->id(), (*it)->port());
        (*it)->stop();
        if (control_)
          control_->broadcast({{"event", "board"}, {"board", (*it)->id()},
                               {"port", (*it)->port()}, {"state", "removed"}});
        it = boards_.erase(it);
      } else {
        ++it;
      }
    }
  } catch (const std::exception& e) {
    spdlog::warn("--watch: {}", e.what());
  }
  watch_timer_.expires_after(Millis(options_.watch_interval_ms));
  watch_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) poll_ports();
  });
}

void Daemon::shutdown(const std::string& why) {
  if (stopping_) return;
  stopping_ = true;
  spdlog::info("ahrsd: shutting down ({})", why);
  watch_timer_.cancel();
  if (control_) control_->stop_accepting();
  // Every request in flight ends with shutting_down; the connections stay open for the replies.
  for (const auto& b : boards_) b->stop();
}

void Daemon::finish_shutdown() {
  if (control_) control_->drain();
}

std::shared_ptr<Board> Daemon::select(const std::optional<std::string>& id) const {
  if (boards_.empty()) throw control::error("no_board", "no board: ahrsd has no port open");
  if (!id || id->empty()) {
    std::vector<std::shared_ptr<Board>> live;
    for (const auto& b : boards_)
      if (!b->retired()) live.push_back(b);
    if (live.size() == 1) return live.front();
    if (live.empty() && boards_.size() == 1) return boards_.front();
    std::string names;
    for (const auto& b : boards_) names += (names.empty() ? "" : ", ") + b->id();
    throw control::error("ambiguous_board",
                         "several boards (" + names + "): choose one with --board ID");
  }
  for (const auto& b : boards_)
    if (!b->retired() && b->matches(*id)) return b;
  for (const auto& b : boards_)
    if (b->retired() && b->has_info() && *id == b->info().serial) return b;
  throw control::error("board_not_found", "board not found: " + *id);
}

// A board is its serial number. The retired entry stays listed (offline, with the reason) until
// its serial answers again on some port, or another board retires on the same port; the port
// gets a new entry, which opens it afresh and learns the newcomer's serial from its hello.
void Daemon::board_replaced(const Board& board, const proto::Info& newcomer) {
  spdlog::warn("board {} on {}: the port now leads to board {}: a new board entry takes the port",
               board.id(), board.port(), newcomer.serial);
  std::erase_if(boards_, [&](const std::shared_ptr<Board>& b) {
    return b.get() != &board && b->retired() && same_port(b->port(), board.port());
  });
  asio::post(io_, [this, port = board.port(), watched = board.watched()] {
    if (!stopping_) add_board(port, watched);
  });
}

void Daemon::board_changed(const Board& board, const std::string& what) {
  if (what == "session" || what == "rebooted") {
    std::erase_if(boards_, [&](const std::shared_ptr<Board>& b) {
      return b.get() != &board && b->retired() && b->id() == board.id();
    });
  }
  if (!control_) return;
  ojson e{{"event", "board"}, {"board", board.id()}, {"port", board.port()}, {"state", what}};
  if (!board.online() && !board.link().last_error().empty())
    e["reason"] = board.link().last_error();
  control_->broadcast(e);
}

}  // namespace ahrs::ahrsd
