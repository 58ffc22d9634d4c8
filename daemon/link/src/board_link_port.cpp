// BoardLink's port: opening it (and again, after it was lost or its path moved to another
// device), reading and decoding what arrives, and writing frames in order. The sessions,
// requests and retries on top of it are in board_link.cpp.
#include "ahrs/link/board_link.hpp"

#include <sys/stat.h>

#include <boost/asio/write.hpp>

namespace ahrs::link {

using boost::system::error_code;

void BoardLink::open_port() {
  if (stopping_) return;
  error_code ec;
  port_.open(options_.path, ec);
  using P = asio::serial_port;
  if (!ec) port_.set_option(P::baud_rate(options_.baud), ec);
  if (!ec) port_.set_option(P::character_size(8), ec);
  if (!ec) port_.set_option(P::parity(P::parity::none), ec);
  if (!ec) port_.set_option(P::stop_bits(P::stop_bits::one), ec);
  if (!ec) port_.set_option(P::flow_control(P::flow_control::none), ec);
  if (ec) {
    error_code ignored;
    port_.close(ignored);
    set_state(LinkState::closed, options_.path + ": " + ec.message());
    last_error_ = options_.path + ": " + ec.message();
    schedule_reopen();
    return;
  }
  struct stat st {};
  opened_device_ = ::fstat(port_.native_handle(), &st) == 0 ? st.st_rdev : 0;
  ++port_generation_;
  ++stats_.port_opens;
  decoder_.reset();
  set_state(LinkState::connecting, "port open, opening a session");
  // Ends any partial frame the board holds (PROTOCOL.md section 2).
  write({proto::kDelimiter});
  read_more();
  send_hello();
}

void BoardLink::schedule_reopen() {
  if (stopping_) return;
  reopen_timer_.expires_after(options_.reopen_interval);
  reopen_timer_.async_wait([this, alive = alive_](const error_code& ec) {
    if (!*alive || ec || stopping_) return;
    open_port();
  });
}

void BoardLink::close_port() {
  ++port_generation_;
  ++timer_token_;
  error_code ec;
  port_.cancel(ec);
  port_.close(ec);
  writes_.clear();
  writing_ = false;
  reply_timer_.cancel();
  hello_timer_.cancel();
  ping_timer_.cancel();
  hello_pending_ = false;
  session_ = proto::kNoSession;
}

// The port's path (a symlink: /dev/serial/by-id/..., an emulator's --link) now names another
// device than the one open, or none: whoever is behind the open descriptor is no longer the
// board at this path. Seen after an emulator was killed: its link was opened again while it
// still pointed at the dead pty, which another emulator had received, and when the restarted
// emulator re-pointed the link the port stayed on the other board's pty for good.
bool BoardLink::path_moved() {
  if (opened_device_ == 0) return false;
  struct stat st {};
  return ::stat(options_.path.c_str(), &st) != 0 || st.st_rdev != opened_device_;
}

void BoardLink::port_lost(const std::string& why) {
  ++stats_.port_losses;
  close_port();
  set_state(LinkState::closed, why);
  if (current_) {
    InFlight f = std::move(*current_);
    current_.reset();
    complete(f.pending, Response{Outcome::closed, {}, {}, {}, "the port went away: " + why});
  }
  fail_queue(Outcome::closed, "the port went away: " + why);
  schedule_reopen();
}

void BoardLink::read_more() {
  const uint64_t gen = port_generation_;
  port_.async_read_some(asio::buffer(rx_buf_), [this, gen, alive = alive_](const error_code& ec,
                                                                            size_t n) {
    if (!*alive || gen != port_generation_ || stopping_) return;
    if (ec) {
      port_lost(ec == asio::error::eof ? options_.path + ": the other end closed the port"
                                       : options_.path + ": " + ec.message());
      return;
    }
    stats_.rx_bytes += n;
    for (size_t i = 0; i < n && gen == port_generation_; ++i) {
      if (decoder_.feed(rx_buf_[i]) == proto::FeedResult::frame) on_frame(decoder_.frame());
    }
    note_damage(decoder_.counters());
    if (gen == port_generation_ && !stopping_) read_more();
  });
}

// Frames that arrived damaged since the last read (a run of garbage counts as one) tell the
// estimator the link is lossy, before any request has been measured.
void BoardLink::note_damage(const proto::DecoderCounters& now) {
  const proto::DecoderCounters& was = stats_.decoder;
  const auto grew = [](uint32_t a, uint32_t b) { return b > a ? b - a : 0u; };
  const uint32_t frames = grew(was.crc_errors, now.crc_errors) +
                          grew(was.short_frames, now.short_frames) +
                          grew(was.oversize, now.oversize) +
                          (now.garbage_bytes > was.garbage_bytes ? 1u : 0u);
  if (frames > 0) estimator_.damaged(frames);
  stats_.decoder = now;
}

void BoardLink::write(std::vector<uint8_t> bytes) {
  writes_.push_back(std::move(bytes));
  pump_writes();
}

void BoardLink::pump_writes() {
  if (writing_ || writes_.empty()) return;
  writing_ = true;
  const uint64_t gen = port_generation_;
  asio::async_write(port_, asio::buffer(writes_.front()),
                    [this, gen, alive = alive_](const error_code& ec, size_t n) {
                      if (!*alive || gen != port_generation_ || stopping_) return;
                      writing_ = false;
                      if (ec) {
                        port_lost(options_.path + ": write failed: " + ec.message());
                        return;
                      }
                      stats_.tx_bytes += n;
                      writes_.pop_front();
                      pump_writes();
                    });
}

}  // namespace ahrs::link
