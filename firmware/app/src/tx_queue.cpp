#include "ahrs/app/tx_queue.hpp"

namespace ahrs::app {

bool TxQueue::push(const uint8_t* p, size_t n, Priority prio) {
  const size_t reserve = prio == Priority::reply ? 0 : kReplyReserve;
  if (n + reserve > free()) return false;
  size_t tail = (head_ + used_) % kTxQueueBytes;
  for (size_t i = 0; i < n; ++i) {
    buf_[tail] = p[i];
    tail = tail + 1 == kTxQueueBytes ? 0 : tail + 1;
  }
  used_ += n;
  return true;
}

void TxQueue::drain(Uart& uart) {
  while (used_ > 0) {
    // The contiguous run from head_ to the end of the ring (or of the data).
    size_t run = kTxQueueBytes - head_;
    if (run > used_) run = used_;
    const size_t sent = uart.write(buf_ + head_, run);
    if (sent > run) return;  // a broken Uart; never trust it past what was asked
    head_ = (head_ + sent) % kTxQueueBytes;
    used_ -= sent;
    if (sent < run) return;  // the Uart is full for now
  }
}

}  // namespace ahrs::app
