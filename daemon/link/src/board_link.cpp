// BoardLink's sessions, requests, retries and offline judgement (PROTOCOL.md section 8); the
// port below them is in board_link_port.cpp.
#include "ahrs/link/board_link.hpp"

#include <boost/asio/post.hpp>
#include <algorithm>
#include <cstring>

namespace ahrs::link {

using Clock = std::chrono::steady_clock;
using boost::system::error_code;

BoardLink::BoardLink(asio::io_context& io, LinkOptions options, LinkObserver& observer)
    : io_(io),
      options_(std::move(options)),
      observer_(observer),
      port_(io),
      reply_timer_(io),
      reopen_timer_(io),
      hello_timer_(io),
      ping_timer_(io),
      rx_buf_(4096),
      estimator_(EstimatorLimits{options_.reply_timeout, options_.min_reply_timeout,
                                 options_.retries, options_.max_attempts}),
      alive_(std::make_shared<bool>(true)) {}

BoardLink::~BoardLink() {
  *alive_ = false;
  error_code ec;
  port_.close(ec);
}

void BoardLink::start() {
  stopping_ = false;
  open_port();
}

void BoardLink::stop() {
  if (state_ == LinkState::stopped) return;
  stopping_ = true;
  close_port();
  reopen_timer_.cancel();
  if (current_) {
    InFlight f = std::move(*current_);
    current_.reset();
    complete(f.pending, Response{Outcome::stopped, {}, {}, {}, "the daemon is shutting down"});
  }
  fail_queue(Outcome::stopped, "the daemon is shutting down");
  set_state(LinkState::stopped, "stopped");
}

void BoardLink::retire(const std::string& why) {
  if (state_ == LinkState::stopped || retired_) return;
  retired_ = true;
  stopping_ = true;
  close_port();
  reopen_timer_.cancel();
  const std::string text = "board offline: " + why;
  if (current_) {
    InFlight f = std::move(*current_);
    current_.reset();
    complete(f.pending, Response{Outcome::offline, {}, {}, {}, text});
  }
  fail_queue(Outcome::offline, text);
  if (state_ != LinkState::offline) ++stats_.went_offline;
  set_state(LinkState::offline, why);
  last_error_ = why;
}

// --- Measurements -------------------------------------------------------------------------

double BoardLink::attempt_loss(size_t bytes) const { return estimator_.attempt_loss(bytes); }
int BoardLink::attempts_for(size_t bytes) const { return estimator_.attempts_for(bytes); }
Millis BoardLink::reply_timeout_now() const { return estimator_.reply_timeout(); }

// An answered request, to the estimator: the round trip of its last attempt (used only when
// that was its first).
void BoardLink::measure(const InFlight& f, size_t reply_bytes) {
  const double rtt = std::chrono::duration<double, std::milli>(Clock::now() - f.sent_at).count();
  estimator_.answered(f.pending.type, f.frame.size, reply_bytes, f.attempts, rtt);
  stats_.byte_loss = estimator_.byte_loss();
  stats_.srtt_ms = estimator_.srtt_ms();
  stats_.reply_timeout_ms = static_cast<double>(reply_timeout_now().count());
}

// --- Frames -------------------------------------------------------------------------------

void BoardLink::on_frame(const proto::Frame& f) {
  switch (f.header.kind) {
    case proto::Kind::reply: return on_reply(f);
    case proto::Kind::event: return on_event_frame(f);
    default: ++stats_.foreign_frames; return;  // a request: an echo, or another host
  }
}

// A reply (or ack/nack) answers the request in flight when its seq, session and type (or the
// request type an ack/nack names) are the request's; anything else is counted and dropped.
std::optional<Response> BoardLink::match_reply(const proto::Frame& f) {
  if (!current_ || f.header.seq != current_->seq) {
    ++stats_.stale_replies;
    return std::nullopt;
  }
  const uint32_t expected_session =
      current_->pending.type == proto::msg_type::hello ? current_->hello_session : session_;
  if (f.header.session != expected_session) {
    ++stats_.stale_replies;
    return std::nullopt;
  }
  Response r;
  r.header = f.header;
  r.payload.assign(f.payload, f.payload + f.payload_size);
  const proto::MsgType want = current_->pending.type;
  proto::MsgType names = f.header.type;  // the request type the reply names
  if (f.header.type == proto::msg_type::ack) {
    proto::Ack ack;
    if (proto::decode_message(f, ack) != proto::Status::ok) {
      ++stats_.bad_payloads;
      return std::nullopt;
    }
    names = ack.request_type;
    r.outcome = Outcome::reply;
  } else if (f.header.type == proto::msg_type::nack) {
    if (proto::decode_message(f, r.nack) != proto::Status::ok) {
      ++stats_.bad_payloads;
      return std::nullopt;
    }
    names = r.nack.request_type;
    r.outcome = Outcome::nack;
    r.error = std::string("nack ") + proto::error_code_text(r.nack.code);
  } else {
    r.outcome = Outcome::reply;
  }
  if (names != want) {
    ++stats_.stale_replies;
    return std::nullopt;
  }
  return r;
}

void BoardLink::on_reply(const proto::Frame& f) {
  std::optional<Response> r = match_reply(f);
  if (!r) return;
  last_answer_ = Clock::now();
  ++stats_.requests;
  measure(*current_, f.payload_size);
  if (r->outcome == Outcome::nack) {
    ++stats_.nacks;
    if (retry_after_nack(r->nack.code)) return;
  }
  finish(std::move(*r));
}

// PROTOCOL.md section 8's nacks that the link handles itself. True when the request in flight
// was taken back (sent again later); false when the nack goes to the caller.
bool BoardLink::retry_after_nack(proto::ErrorCode code) {
  Pending& p = current_->pending;
  switch (code) {
    case proto::ErrorCode::bad_session:
      // Not executed: the board rebooted or another host took over. New session, then the
      // same request as a new one (once).
      session_ = proto::kNoSession;
      if (!p.internal && !p.resessioned) {
        p.resessioned = true;
        requeue_front();
        send_hello();
        return true;
      }
      hello_pending_ = true;  // finish() sends it before anything else
      return false;
    case proto::ErrorCode::sequence_reused:
      if (!p.internal && !p.resessioned) {
        p.resessioned = true;
        requeue_front();
        send_next();
        return true;
      }
      return false;
    case proto::ErrorCode::busy:
      if (Clock::now() - p.first_try + options_.busy_wait < options_.busy_limit) {
        hold_for_busy_wait();
        return true;
      }
      return false;
    default: return false;
  }
}

// The request in flight goes back to the front of the queue, to be sent as a new request.
void BoardLink::requeue_front() {
  ++timer_token_;
  Pending again = std::move(current_->pending);
  current_.reset();
  enqueue(std::move(again), true);
}

// The request in flight is sent again as a new request after busy_wait; the queue goes on
// meanwhile.
void BoardLink::hold_for_busy_wait() {
  ++timer_token_;
  auto held = std::make_shared<Pending>(std::move(current_->pending));
  current_.reset();
  auto timer = std::make_shared<asio::steady_timer>(io_, options_.busy_wait);
  timer->async_wait([this, timer, held, alive = alive_](const error_code&) {
    if (!*alive) return;
    if (state_ != LinkState::online) {
      complete(*held, Response{Outcome::offline, {}, {}, {}, "board offline"});
      return;
    }
    enqueue(std::move(*held), true);
    send_next();
  });
  send_next();
}

void BoardLink::on_event_frame(const proto::Frame& f) {
  ++stats_.events;
  if (have_event_seq_) {
    const uint32_t gap = f.header.seq - event_seq_ - 1u;
    if (gap != 0 && gap < 0x80000000u) stats_.lost_events += gap;
  }
  have_event_seq_ = true;
  event_seq_ = f.header.seq;
  // Events of another session belong to another host (or arrived just before ours opened).
  if (f.header.session != session_ && f.header.session != proto::kNoSession) {
    ++stats_.foreign_frames;
    return;
  }
  observer_.on_event(f);
}

// --- Requests -----------------------------------------------------------------------------

void BoardLink::request(proto::MsgType type, Encoder encode, Callback done) {
  Pending p;
  p.type = type;
  p.encode = std::move(encode);
  p.done = std::move(done);
  p.first_try = Clock::now();
  if (state_ != LinkState::online) {
    Outcome o = Outcome::offline;
    std::string why = "board offline";
    if (state_ == LinkState::closed) {
      o = Outcome::closed;
      why = "board port " + options_.path + " is not open";
    } else if (retired_) {
      o = Outcome::offline;
      why = "board offline";
    } else if (state_ == LinkState::stopped) {
      o = Outcome::stopped;
      why = "the daemon is shutting down";
    } else if (state_ == LinkState::connecting) {
      why = "board not answering yet";
    }
    if (!last_error_.empty()) why += " (" + last_error_ + ")";
    complete(p, Response{o, {}, {}, {}, why});
    return;
  }
  enqueue(std::move(p), false);
  send_next();
}

void BoardLink::enqueue(Pending p, bool front) {
  if (front) {
    queue_.push_front(std::move(p));
  } else {
    queue_.push_back(std::move(p));
  }
}

void BoardLink::send_next() {
  if (current_ || stopping_) return;
  if (state_ == LinkState::closed || state_ == LinkState::stopped) return;
  InFlight f;
  if (hello_pending_) {
    hello_pending_ = false;
    const uint32_t proposed = random_session_id();
    f.hello_session = proposed;
    f.pending.type = proto::msg_type::hello;
    f.pending.internal = true;
    f.pending.first_try = Clock::now();
    f.pending.encode = [proposed](uint32_t, uint32_t seq, proto::EncodedFrame& out) {
      return proto::encode_request(proto::Hello{}, proposed, seq, out);
    };
    f.pending.done = [this, proposed, alive = alive_](Response r) {
      if (*alive) on_hello(r, proposed);
    };
    // Offline, a hello goes once per hello_interval (PROTOCOL.md section 8), with the resends
    // beyond the clean link's that the measured loss asks for (none on a clean link).
    const int attempts = attempts_for(estimator_.expected_reply(proto::msg_type::hello) + 16);
    f.max_attempts = state_ == LinkState::offline ? attempts - options_.retries : attempts;
  } else {
    // No session (a bad_session nack was answered by a hello whose reply is not handled yet):
    // the queue waits for on_hello, or a request would go out in session 0 and be refused.
    if (queue_.empty() || state_ != LinkState::online || session_ == proto::kNoSession) return;
    f.pending = std::move(queue_.front());
    queue_.pop_front();
  }
  f.seq = ++seq_;
  const uint32_t session = f.pending.type == proto::msg_type::hello ? f.hello_session : session_;
  const proto::Status st = f.pending.encode(session, f.seq, f.frame);
  if (st != proto::Status::ok) {
    complete(f.pending, Response{Outcome::error, {}, {}, {},
                                 std::string("cannot encode the request: ") +
                                     proto::status_text(st)});
    return send_next();
  }
  if (f.pending.type != proto::msg_type::hello)
    f.max_attempts = attempts_for(f.frame.size + estimator_.expected_reply(f.pending.type));
  current_ = std::move(f);
  transmit();
}

void BoardLink::transmit() {
  InFlight& f = *current_;
  std::vector<uint8_t> bytes;
  bytes.reserve(f.frame.size + 1);
  if (f.attempts > 0) bytes.push_back(proto::kDelimiter);  // ends a partial frame first
  bytes.insert(bytes.end(), f.frame.bytes, f.frame.bytes + f.frame.size);
  ++f.attempts;
  // The timeout counts from the last byte sent: add the time the bytes take on the wire.
  const auto wire = std::chrono::microseconds(bytes.size() * 10u * 1000000u / options_.baud);
  write(std::move(bytes));
  f.sent_at = Clock::now();
  if (f.attempts == 1) f.first_at = f.sent_at;
  const uint64_t token = ++timer_token_;
  // Each resend waits a quarter longer, up to twice the measured timeout: a reply that was only
  // late still arrives (every attempt has the same seq, so it answers the request) and a loaded
  // host sends fewer needless resends, while a lossy link is not slowed down much.
  const Millis base = reply_timeout_now();
  const Millis wait = std::min({base + base * (f.attempts - 1) / 4, base * 2, options_.reply_timeout});
  reply_timer_.expires_after(std::max(wait, base) + wire);
  reply_timer_.async_wait([this, token, alive = alive_](const error_code& ec) {
    if (!*alive || ec) return;
    on_reply_timeout(token);
  });
}

// A request is given up only after its attempts AND the clean link's whole budget (retries + 1
// times reply_timeout, 800 ms): the measured round trip of an idle emulator is about a
// millisecond, so its timeout falls to min_reply_timeout, and a host that stalls for a few
// hundred milliseconds (a loaded CI machine, a swapping bench PC) would otherwise see a board
// that answers as offline. Hellos keep their own pace (hello_interval while offline).
// On a lossy link (attempts lost or frames damaged lately) the budget is lossy_budget: the
// attempts come from a loss measured on the requests that got through, which underestimates it
// early in a session and for long frames (Regress011 at 1e-2 per byte: "no reply to cal_start after 18 attempts",
// some 1.5 s, with the board answering); a board that is gone is judged so a few seconds later.
bool BoardLink::may_resend(const InFlight& f) const {
  if (f.attempts < f.max_attempts) return true;
  if (f.pending.type == proto::msg_type::hello) return false;
  const Millis clean = options_.reply_timeout * (options_.retries + 1);
  const Millis budget = estimator_.lossy() ? std::max(clean, options_.lossy_budget) : clean;
  return Clock::now() - f.first_at < budget;
}

void BoardLink::on_reply_timeout(uint64_t token) {
  if (token != timer_token_ || !current_ || stopping_) return;
  if (may_resend(*current_)) {
    ++stats_.retries;
    transmit();
    return;
  }
  ++stats_.timeouts;
  const bool hello = current_->pending.type == proto::msg_type::hello;
  const std::string why =
      std::string("no reply to ") +
      proto::message_name(current_->pending.type, proto::Kind::request) + " after " +
      std::to_string(current_->attempts) + " attempts";
  Response r{Outcome::offline, {}, {}, {}, "board offline: " + why};
  InFlight f = std::move(*current_);
  current_.reset();
  complete(f.pending, std::move(r));
  if (!hello) go_offline(why);
}

void BoardLink::finish(Response r) {
  ++timer_token_;
  reply_timer_.cancel();
  InFlight f = std::move(*current_);
  current_.reset();
  complete(f.pending, std::move(r));
  send_next();
}

void BoardLink::complete(Pending& p, Response r) {
  if (!p.done) return;
  asio::post(io_, [done = std::move(p.done), r = std::move(r)]() mutable { done(std::move(r)); });
  p.done = nullptr;
}

void BoardLink::fail_queue(Outcome o, const std::string& why) {
  std::deque<Pending> q;
  q.swap(queue_);
  for (Pending& p : q) complete(p, Response{o, {}, {}, {}, why});
}

// --- Sessions -----------------------------------------------------------------------------

void BoardLink::send_hello() {
  hello_pending_ = true;
  send_next();
}

void BoardLink::on_hello(const Response& r, uint32_t proposed) {
  if (stopping_ || state_ == LinkState::closed || state_ == LinkState::stopped) return;
  proto::Info info;
  std::string why;
  if (r.outcome == Outcome::reply && r.decode(info, &why)) {
    if (has_info_ && std::strncmp(info.serial, info_.serial, sizeof info.serial) != 0) {
      const std::string other = std::string(info.serial, strnlen(info.serial, sizeof info.serial));
      const std::string known = std::string(info_.serial, strnlen(info_.serial, sizeof info_.serial));
      const std::string text = options_.path + " now answers as board " + other + ", not " + known +
                               " (another board on this port)";
      retire(text);
      observer_.on_other_board(info, text);
      return;
    }
    const bool rebooted = has_info_ && info.boot_id != info_.boot_id;
    session_ = proposed;
    info_ = info;
    has_info_ = true;
    ++stats_.sessions;
    if (rebooted) {
      ++stats_.reboots;
      have_event_seq_ = false;
    }
    last_answer_ = Clock::now();
    set_state(LinkState::online, "session open");
    last_error_.clear();
    observer_.on_session(info_, rebooted);
    arm_ping();
    send_next();
    return;
  }
  if (r.outcome == Outcome::nack) {
    why = std::string("hello refused: ") + proto::error_code_text(r.nack.code);
    if (r.nack.code == proto::ErrorCode::unsupported_version)
      why += " (board speaks versions " + std::to_string(r.nack.detail & 0xff) + " to " +
             std::to_string((r.nack.detail >> 8) & 0xff) + ")";
  } else if (why.empty()) {
    why = r.error;
  }
  go_offline(why);
}

void BoardLink::go_offline(const std::string& why) {
  if (stopping_ || state_ == LinkState::closed || state_ == LinkState::stopped) return;
  if (state_ != LinkState::offline) {
    ++stats_.went_offline;
    set_state(LinkState::offline, why);
  }
  last_error_ = why;
  session_ = proto::kNoSession;
  ping_timer_.cancel();
  fail_queue(Outcome::offline, "board offline: " + why);
  hello_timer_.expires_after(options_.hello_interval);
  const uint64_t gen = port_generation_;
  hello_timer_.async_wait([this, gen, alive = alive_](const error_code& ec) {
    if (!*alive || ec || gen != port_generation_ || stopping_) return;
    if (path_moved()) return port_lost(options_.path + " now names another device");
    if (state_ == LinkState::offline) send_hello();
  });
}

void BoardLink::set_state(LinkState s, const std::string& why) {
  if (s == state_) return;
  state_ = s;
  if (s != LinkState::online) last_error_ = why;
  observer_.on_link_state(s, why);
}

void BoardLink::arm_ping() {
  ping_timer_.expires_after(options_.ping_interval);
  const uint64_t gen = port_generation_;
  ping_timer_.async_wait([this, gen, alive = alive_](const error_code& ec) {
    if (!*alive || ec || gen != port_generation_ || stopping_) return;
    if (state_ != LinkState::online) return;
    if (path_moved()) return port_lost(options_.path + " now names another device");
    if (!current_ && queue_.empty() && Clock::now() - last_answer_ >= options_.ping_interval) {
      Pending p;
      p.type = proto::msg_type::ping;
      p.internal = true;
      p.first_try = Clock::now();
      p.encode = [](uint32_t session, uint32_t seq, proto::EncodedFrame& out) {
        return proto::encode_request(proto::Ping{}, session, seq, out);
      };
      p.done = [](Response) {};  // a timeout takes the board offline by itself
      enqueue(std::move(p), false);
      send_next();
    }
    arm_ping();
  });
}

}  // namespace ahrs::link
