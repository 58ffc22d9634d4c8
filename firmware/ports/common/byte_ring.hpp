// A byte FIFO between one interrupt handler and the main loop: one side only pushes, the other
// only pops, so neither needs to mask interrupts. Each index is written by one side alone and
// read by the other; the data byte is stored before the index that publishes it (the signal
// fence keeps the compiler from reordering them; a single Cortex-M4 core needs no more).
// Capacity N - 1 bytes, N a power of two. Portable: tests/qemu checks it on the host.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace ahrs::port {

template <uint32_t N>
class ByteRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "N must be a power of two");

 public:
  static constexpr uint32_t kCapacity = N - 1;

  // Producer side. False when full (the byte is not stored).
  bool push(uint8_t b) {
    const uint32_t head = head_;
    const uint32_t next = (head + 1) & (N - 1);
    if (next == tail_) return false;
    buf_[head] = b;
    std::atomic_signal_fence(std::memory_order_release);
    head_ = next;
    return true;
  }

  // Producer side: stores as many of the n bytes as fit, returns how many.
  size_t push(const uint8_t* p, size_t n) {
    size_t done = 0;
    while (done < n && push(p[done])) ++done;
    return done;
  }

  // Consumer side. False when empty.
  bool pop(uint8_t& b) {
    const uint32_t tail = tail_;
    if (tail == head_) return false;
    std::atomic_signal_fence(std::memory_order_acquire);
    b = buf_[tail];
    std::atomic_signal_fence(std::memory_order_release);
    tail_ = (tail + 1) & (N - 1);
    return true;
  }

  // Consumer side: takes up to max bytes, returns how many.
  size_t pop(uint8_t* p, size_t max) {
    size_t done = 0;
    while (done < max && pop(p[done])) ++done;
    return done;
  }

  bool empty() const { return head_ == tail_; }
  uint32_t size() const { return (head_ - tail_) & (N - 1); }

 private:
  volatile uint32_t head_ = 0;  // next slot to fill: written by the producer only
  volatile uint32_t tail_ = 0;  // next slot to take: written by the consumer only
  uint8_t buf_[N] = {};
};

}  // namespace ahrs::port
