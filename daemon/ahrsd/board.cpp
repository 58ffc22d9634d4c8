#include "board.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "ahrs/control_codes.hpp"
#include "json_msg.hpp"

namespace ahrs::ahrsd {

Board::Board(asio::io_context& io, link::LinkOptions options, BoardSink& sink, bool watched)
    : io_(io), link_(io, std::move(options), *this), sink_(sink), watched_(watched) {}

Board::~Board() = default;

void Board::start() { link_.start(); }

void Board::stop() {
  stopped_ = true;
  link_.stop();
  close_subscribers();
}

// Every stream subscriber and watcher of this board sees its mailbox closed: the board is gone
// (stopped, or its port now answers as another board).
void Board::close_subscribers() {
  auto close_all = [](auto& subs) {
    for (auto& w : subs)
      if (auto m = w.lock()) m->close();
  };
  close_all(raw_subs_);
  close_all(heading_subs_);
  close_all(cal_watchers_);
  close_all(state_watchers_);
}

std::string Board::id() const {
  if (has_info() && info().serial[0] != '\0') return info().serial;
  return port();
}

bool Board::matches(const std::string& who) const {
  return who == port() || (has_info() && who == info().serial);
}

ojson Board::describe() const {
  const link::LinkStats& s = link_.stats();
  ojson o;
  o["id"] = id();
  o["port"] = port();
  o["state"] = link::state_name(state());
  if (!online() && !link_.last_error().empty()) o["reason"] = link_.last_error();
  o["serial"] = has_info() ? ojson(info().serial) : ojson(nullptr);
  o["watched"] = watched_;
  o["busy"] = busy_with_.empty() ? ojson(nullptr) : ojson(busy_with_);
  if (has_info()) {
    const proto::Info& i = info();
    o["firmware"] = std::to_string(i.firmware_major) + "." + std::to_string(i.firmware_minor) +
                    "." + std::to_string(i.firmware_patch);
    o["boot_id"] = i.boot_id;
    o["sensor_model"] = i.sensor_model;
  }
  o["session"] = link_.session();
  o["link"] = {{"requests", s.requests},         {"retries", s.retries},
               {"timeouts", s.timeouts},         {"nacks", s.nacks},
               {"stale_replies", s.stale_replies}, {"bad_payloads", s.bad_payloads + bad_events_},
               {"events", s.events},             {"lost_events", s.lost_events},
               {"sessions", s.sessions},         {"reboots", s.reboots},
               {"went_offline", s.went_offline}, {"port_opens", s.port_opens},
               {"port_losses", s.port_losses},   {"rx_bytes", s.rx_bytes},
               {"tx_bytes", s.tx_bytes},         {"crc_errors", s.decoder.crc_errors},
               {"short_frames", s.decoder.short_frames}, {"oversize_frames", s.decoder.oversize},
               {"garbage_bytes", s.decoder.garbage_bytes}, {"frames", s.decoder.frames_ok},
               {"byte_loss", s.byte_loss}, {"srtt_ms", s.srtt_ms},
               {"reply_timeout_ms", s.reply_timeout_ms}};
  return o;
}

asio::awaitable<bool> Board::wait_online(Millis timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto watcher = std::make_shared<Mailbox<int>>(io_.get_executor());
  state_watchers_.push_back(watcher);
  while (!online() && !stopped_) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) break;
    (void)co_await watcher->pop(left);
    if (watcher->closed()) break;
  }
  co_return online() && !stopped_;
}

template <class T>
void Board::prune(std::vector<std::weak_ptr<Mailbox<T>>>& v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](const auto& w) { return w.expired(); }), v.end());
}

// --- Streams ------------------------------------------------------------------------------

Board::Claim Board::claim(std::string what) {
  if (busy()) throw control::error("board_busy", "board " + id() + " is busy: " + busy_with_);
  set_busy(std::move(what));
  return Claim(*this);
}

asio::awaitable<Board::Subscription<proto::RawSample>> Board::subscribe_raw(uint16_t divider) {
  prune(raw_subs_);
  if (!raw_subs_.empty() && divider != raw_divider_)
    throw control::error("board_busy", "board " + id() +
                                           ": the raw stream is in use with divider " +
                                           std::to_string(raw_divider_));
  auto m = std::make_shared<Mailbox<proto::RawSample>>(io_.get_executor());
  const bool first = raw_subs_.empty();
  raw_subs_.push_back(m);
  if (first) {
    raw_divider_ = divider;
    proto::RawStream req;
    req.enable = true;
    req.divider = divider;
    const link::Response r = co_await call(req);
    if (!r.ok()) {
      release(m);
      throw control::error(r.outcome == link::Outcome::nack ? "nack" : "board_offline",
                           "board " + id() + ": cannot start the raw stream: " + r.error);
    }
  }
  co_return Subscription<proto::RawSample>(*this, std::move(m));
}

void Board::release(const std::shared_ptr<Mailbox<proto::RawSample>>& m) {
  raw_subs_.erase(std::remove_if(raw_subs_.begin(), raw_subs_.end(),
                                 [&](const auto& w) { return w.expired() || w.lock() == m; }),
                  raw_subs_.end());
  if (raw_subs_.empty() && !stopped_) send_stream_request(true, false);
}

asio::awaitable<Board::Subscription<proto::HeadingSample>> Board::subscribe_heading(
    HeadingOptions options) {
  prune(heading_subs_);
  if (!heading_subs_.empty() && !(options == heading_options_))
    throw control::error("board_busy",
                         "board " + id() + ": the heading stream is in use with other settings");
  auto m = std::make_shared<Mailbox<proto::HeadingSample>>(io_.get_executor());
  const bool first = heading_subs_.empty();
  heading_subs_.push_back(m);
  if (first) {
    heading_options_ = options;
    proto::HeadingStream req;
    req.enable = true;
    req.divider = options.divider;
    req.reference = options.reference;
    req.declination_deg = options.declination_deg;
    const link::Response r = co_await call(req);
    if (!r.ok()) {
      release(m);
      throw control::error(r.outcome == link::Outcome::nack ? "nack" : "board_offline",
                           "board " + id() + ": cannot start the heading stream: " + r.error);
    }
  }
  co_return Subscription<proto::HeadingSample>(*this, std::move(m));
}

void Board::release(const std::shared_ptr<Mailbox<proto::HeadingSample>>& m) {
  heading_subs_.erase(std::remove_if(heading_subs_.begin(), heading_subs_.end(),
                                     [&](const auto& w) { return w.expired() || w.lock() == m; }),
                      heading_subs_.end());
  if (heading_subs_.empty() && !stopped_) send_stream_request(false, false);
}

void Board::send_stream_request(bool raw, bool enable) {
  if (!online()) return;
  const auto done = [this, raw, enable](link::Response r) {
    if (!r.ok() && !stopped_)
      spdlog::warn("board {}: cannot {} the {} stream: {}", id(), enable ? "restart" : "stop",
                   raw ? "raw" : "heading", r.error);
  };
  if (raw) {
    proto::RawStream req;
    req.enable = enable;
    req.divider = raw_divider_;
    link_.request(req, done);
  } else {
    proto::HeadingStream req;
    req.enable = enable;
    req.divider = heading_options_.divider;
    req.reference = heading_options_.reference;
    req.declination_deg = heading_options_.declination_deg;
    link_.request(req, done);
  }
}

// A new session stops both streams on the board (PROTOCOL.md section 6): start them again for
// the operations still listening.
void Board::enable_streams() {
  prune(raw_subs_);
  prune(heading_subs_);
  if (!raw_subs_.empty()) send_stream_request(true, true);
  if (!heading_subs_.empty()) send_stream_request(false, true);
}

std::shared_ptr<Mailbox<CalEvent>> Board::watch_calibration() {
  prune(cal_watchers_);
  auto m = std::make_shared<Mailbox<CalEvent>>(io_.get_executor());
  cal_watchers_.push_back(m);
  return m;
}

// --- Link observer ------------------------------------------------------------------------

void Board::on_link_state(link::LinkState state, const std::string& why) {
  if (!stopped_) {
    if (state == link::LinkState::online) {
      spdlog::info("board {} on {}: online", id(), port());
    } else if (state == link::LinkState::connecting) {
      spdlog::debug("board {} on {}: port open", id(), port());
    } else {
      spdlog::warn("board {} on {}: {} ({})", id(), port(), link::state_name(state), why);
    }
  }
  prune(state_watchers_);
  for (auto& w : state_watchers_)
    if (auto m = w.lock()) m->push(static_cast<int>(state));
  if (!stopped_) sink_.board_changed(*this, link::state_name(state));
}

void Board::on_session(const proto::Info& info, bool rebooted) {
  spdlog::info("board {} on {}: session {:08x}, firmware {}.{}.{}, boot {:08x}{}", info.serial,
               port(), link_.session(), info.firmware_major, info.firmware_minor,
               info.firmware_patch, info.boot_id, rebooted ? " (the board rebooted)" : "");
  enable_streams();
  prune(state_watchers_);
  for (auto& w : state_watchers_)
    if (auto m = w.lock()) m->push(-1);
  sink_.board_changed(*this, rebooted ? "rebooted" : "session");
}

// A board is its serial number: the run in progress, the streams and whoever waits for this
// board end (board_offline with `why`); the daemon gives the port to a new board entry.
void Board::on_other_board(const proto::Info& newcomer, const std::string& why) {
  spdlog::warn("board {} on {}: offline for good: {}; {} is a new board", id(), port(), why,
               newcomer.serial);
  stopped_ = true;
  close_subscribers();
  sink_.board_replaced(*this, newcomer);
}

void Board::on_event(const proto::Frame& frame) {
  proto::DecodeError err;
  const proto::Status st = proto::dispatch(frame, *this, &err);
  if (st != proto::Status::ok) {
    ++bad_events_;
    spdlog::debug("board {}: dropped an event of type 0x{:02x}: {} ({})", id(),
                  static_cast<unsigned>(frame.header.type), proto::status_text(st), err.field);
  }
}

void Board::operator()(const proto::RawSample& m, const proto::FrameHeader&) {
  for (auto& w : raw_subs_)
    if (auto mb = w.lock()) mb->push(m);
}

void Board::operator()(const proto::HeadingSample& m, const proto::FrameHeader&) {
  for (auto& w : heading_subs_)
    if (auto mb = w.lock()) mb->push(m);
}

void Board::operator()(const proto::CalProgress& m, const proto::FrameHeader&) {
  for (auto& w : cal_watchers_)
    if (auto mb = w.lock()) mb->push(CalEvent{m});
}

void Board::operator()(const proto::CalResult& m, const proto::FrameHeader&) {
  for (auto& w : cal_watchers_)
    if (auto mb = w.lock()) mb->push(CalEvent{m});
}

void Board::operator()(const proto::Log& m, const proto::FrameHeader&) {
  const char* text = m.text;
  switch (m.level) {
    case proto::LogLevel::debug: spdlog::debug("board {} says: {} (code {})", id(), text, m.code); break;
    case proto::LogLevel::info: spdlog::info("board {} says: {} (code {})", id(), text, m.code); break;
    case proto::LogLevel::warning: spdlog::warn("board {} says: {} (code {})", id(), text, m.code); break;
    case proto::LogLevel::error: spdlog::error("board {} says: {} (code {})", id(), text, m.code); break;
  }
}

}  // namespace ahrs::ahrsd
