#include "board_link.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

namespace onboard {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

proto::Frame Received::frame() const {
  proto::Frame f;
  f.header = header;
  f.payload = payload.data();
  f.payload_size = payload.size();
  return f;
}

BoardLink::BoardLink(const std::string& path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw LinkError("cannot open " + path + ": " + std::strerror(errno));
  termios t{};
  if (::tcgetattr(fd_, &t) == 0) {
    ::cfmakeraw(&t);
    ::cfsetspeed(&t, B115200);
    ::tcsetattr(fd_, TCSANOW, &t);
  }
  const uint8_t zero = proto::kDelimiter;
  send(&zero, 1);
}

BoardLink::~BoardLink() {
  if (fd_ >= 0) ::close(fd_);
}

void BoardLink::send(const uint8_t* p, size_t n) {
  const auto t0 = Clock::now();
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR)
      throw LinkError(std::string("write to the board: ") + std::strerror(errno));
    if (since(t0) > 5.0) throw LinkError("write to the board: stalled for 5 s");
    pollfd pf{fd_, POLLOUT, 0};
    ::poll(&pf, 1, 50);
  }
}

void BoardLink::on_frame(const proto::Frame& f) {
  Received r;
  r.header = f.header;
  r.payload.assign(f.payload, f.payload + f.payload_size);
  if (f.header.kind == proto::Kind::event) {
    if (have_event_seq_ && f.header.seq != event_seq_ + 1) {
      // A smaller seq is a reboot (the counter restarts); a larger one counts lost events.
      if (f.header.seq > event_seq_) event_gaps_ += f.header.seq - event_seq_ - 1;
    }
    have_event_seq_ = true;
    event_seq_ = f.header.seq;
    events_.push_back(std::move(r));
  } else if (f.header.kind == proto::Kind::reply) {
    replies_.push_back(std::move(r));
  }
}

void BoardLink::read_for(double timeout_s, proto::MsgType type, uint32_t seq, bool want_reply) {
  const auto t0 = Clock::now();
  for (;;) {
    if (want_reply) {
      for (const Received& r : replies_)
        if (r.header.seq == seq && r.header.session == session_) return;
    }
    const double left = timeout_s - since(t0);
    if (left <= 0) return;
    pollfd pf{fd_, POLLIN, 0};
    const int ms = static_cast<int>(left * 1000) + 1;
    if (::poll(&pf, 1, ms) <= 0) continue;
    uint8_t buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n <= 0) throw LinkError("the board's port went away");
    for (ssize_t i = 0; i < n; ++i)
      if (decoder_.feed(buf[i]) == proto::FeedResult::frame) on_frame(decoder_.frame());
  }
  (void)type;
}

void BoardLink::pump(double timeout_s) { read_for(timeout_s, proto::MsgType{}, 0, false); }

std::deque<Received> BoardLink::take_events() {
  std::deque<Received> out;
  out.swap(events_);
  return out;
}

bool BoardLink::exchange(const proto::EncodedFrame& req, proto::MsgType type, uint32_t seq,
                         Received& reply, const char* name) {
  for (int attempt = 0; attempt <= max_retries; ++attempt) {
    if (attempt > 0) {
      ++retries_;
      const uint8_t zero = proto::kDelimiter;
      send(&zero, 1);
    }
    send(req.bytes, req.size);
    read_for(reply_timeout_s, type, seq, true);
    // The reply to this request: same seq and session, and its type, or ack/nack naming it.
    for (auto it = replies_.begin(); it != replies_.end(); ++it) {
      if (it->header.seq != seq || it->header.session != session_) continue;
      const bool acked = (proto::frame_is<proto::Ack>(it->header) ||
                          proto::frame_is<proto::Nack>(it->header)) &&
                         !it->payload.empty() && it->payload[0] == static_cast<uint8_t>(type);
      if (it->header.type == type || acked) {
        reply = std::move(*it);
        replies_.clear();  // anything else is a stale duplicate
        return true;
      }
    }
  }
  (void)name;
  return false;
}

proto::Info BoardLink::hello(double timeout_s) {
  static std::mt19937 rng{std::random_device{}()};
  const auto t0 = Clock::now();
  for (;;) {
    uint32_t id = 0;
    while (id == 0) id = rng();
    session_ = id;
    proto::Hello h;
    h.min_version = 1;
    h.max_version = 1;
    proto::Info info;
    proto::Nack nack;
    try {
      if (!call(h, info, nack))
        throw LinkError(std::string("hello: nack ") + proto::error_code_text(nack.code));
      return info;
    } catch (const LinkError& e) {
      if (std::string(e.what()).find("no reply") == std::string::npos || since(t0) > timeout_s)
        throw;
    }
    pump(1.0);
  }
}

}  // namespace onboard
