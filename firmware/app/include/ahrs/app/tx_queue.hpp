// Outgoing bytes between the App and a non-blocking Uart: whole frames go in or nothing does, so
// a full link drops frames (counted, seen by the host as a sequence gap) instead of cutting one
// in half or blocking the main loop.
//
// Replies may use the whole buffer; streams and other events must leave kReplyReserve bytes
// free, so a reply always finds room behind a burst of samples.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "ahrs/protocol/frame.hpp"

namespace ahrs::app {

inline constexpr size_t kTxQueueBytes = 2048;
inline constexpr size_t kReplyReserve = 2 * ahrs::protocol::kMaxEncodedFrame;

class TxQueue {
 public:
  enum class Priority : uint8_t { event = 0, reply = 1 };

  // Queues all n bytes, or none (false) when they do not fit.
  [[nodiscard]] bool push(const uint8_t* p, size_t n, Priority prio);
  // Moves as much as the Uart takes right now.
  void drain(Uart& uart);

  size_t used() const { return used_; }
  size_t free() const { return kTxQueueBytes - used_; }

 private:
  uint8_t buf_[kTxQueueBytes] = {};  // ring, 2 KB
  size_t head_ = 0;                  // next byte to send
  size_t used_ = 0;
};

}  // namespace ahrs::app
