#include "link_uart.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <limits>

namespace ahrs::emu {
namespace {

// PCG32 streams of the fault generators (the physics uses others).
constexpr uint64_t kRxStream = 0x7278;  // "rx"
constexpr uint64_t kTxStream = 0x7478;  // "tx"

}  // namespace

LinkUart::LinkUart(Pty& pty, const FaultSpec& faults, uint64_t seed,
                   std::function<void(const std::string&)> on_reconnect)
    : pty_(pty),
      spec_(faults),
      rx_faults_(faults, faults.rx, seed, kRxStream),
      tx_faults_(faults, faults.tx, seed, kTxStream),
      on_reconnect_(std::move(on_reconnect)) {}

void LinkUart::push(Queue& q, FaultChannel& f, uint8_t b) {
  scratch_.clear();
  const double stall = f.pass(b, scratch_);
  if (stall > 0.0) q.stalls.emplace_back(q.popped + q.bytes.size(), stall);
  q.bytes.insert(q.bytes.end(), scratch_.begin(), scratch_.end());
}

bool LinkUart::ready(Queue& q, double& until) {
  if (q.bytes.empty() || now_ < until) return false;
  if (!q.stalls.empty() && q.stalls.front().first <= q.popped) {
    until = now_ + q.stalls.front().second;
    q.stalls.pop_front();
    return now_ >= until;
  }
  return true;
}

size_t LinkUart::read(uint8_t* buf, size_t max) {
  size_t n = 0;
  while (n < max && ready(rx_, rx_until_)) {
    buf[n++] = rx_.bytes.front();
    rx_.bytes.pop_front();
    ++rx_.popped;
  }
  return n;
}

size_t LinkUart::write(const uint8_t* buf, size_t n) {
  if (hung_up_) return n;  // the wire is cut: what the board sends goes nowhere
  const size_t room = tx_.bytes.size() >= kTxCapacity ? 0 : kTxCapacity - tx_.bytes.size();
  const size_t take = std::min(n, room);
  for (size_t i = 0; i < take; ++i) push(tx_, tx_faults_, buf[i]);
  counters_.tx_refused += n - take;
  return take;
}

void LinkUart::service(double now_s) {
  now_ = now_s;
  if (spec_.hangup_after_s >= 0.0 && !hangup_done_ && !hung_up_ && now_ >= spec_.hangup_after_s) {
    pty_.close();
    hung_up_ = true;
    reopen_at_ = now_ + spec_.hangup_down_s;
    rx_.clear();
    tx_.clear();
    rx_until_ = tx_until_ = 0.0;
    ++counters_.hangups;
  }
  if (hung_up_) {
    if (now_ < reopen_at_) return;
    pty_.open();
    hung_up_ = false;
    hangup_done_ = true;
    if (on_reconnect_) on_reconnect_(pty_.slave_path());
  }
  // Host to board: read what the pty has, while the receive queue has room.
  uint8_t buf[512];
  while (rx_.bytes.size() < kRxCapacity) {
    const ssize_t got = ::read(pty_.master_fd(), buf, sizeof buf);
    if (got <= 0) break;  // EAGAIN: nothing more; EIO cannot happen while our slave fd is open
    counters_.rx_bytes += static_cast<uint64_t>(got);
    for (ssize_t i = 0; i < got; ++i) push(rx_, rx_faults_, buf[i]);
  }
  // Board to host: up to the next stall mark, as much as the pty takes.
  while (ready(tx_, tx_until_)) {
    size_t n = tx_.bytes.size();
    if (!tx_.stalls.empty()) n = std::min<size_t>(n, tx_.stalls.front().first - tx_.popped);
    if (n == 0) continue;  // a stall mark at the front: ready() starts it next turn
    n = std::min(n, sizeof buf);
    std::copy_n(tx_.bytes.begin(), n, buf);
    const ssize_t put = ::write(pty_.master_fd(), buf, n);
    if (put <= 0) break;  // EAGAIN: the host is not reading; try again later
    tx_.bytes.erase(tx_.bytes.begin(), tx_.bytes.begin() + put);
    tx_.popped += static_cast<uint64_t>(put);
    counters_.tx_bytes += static_cast<uint64_t>(put);
  }
}

double LinkUart::next_deadline() const {
  double t = std::numeric_limits<double>::infinity();
  if (hung_up_) return reopen_at_;
  if (spec_.hangup_after_s >= 0.0 && !hangup_done_) t = std::min(t, spec_.hangup_after_s);
  if (!rx_.bytes.empty() && rx_until_ > now_) t = std::min(t, rx_until_);
  if (!tx_.bytes.empty() && tx_until_ > now_) t = std::min(t, tx_until_);
  return t;
}

}  // namespace ahrs::emu
