// The board's UART in the emulator: the Uart of hal.hpp over the pty master, with the link
// faults of --fault applied per byte in each direction.
//
// Both directions go through a queue, so the App never blocks: write() accepts what fits in the
// transmit queue (kTxCapacity bytes, like a UART FIFO plus driver ring) and service() moves it
// to the pty as fast as the pty takes it; service() also reads what the host sent into the
// receive queue that read() drains. A delay fault marks a byte: the queue stalls for the delay
// when that byte comes up, then carries on. A hang-up closes the pty (the host sees the port
// vanish), drops what was on the wire, and after the down time opens a new pty and repoints the
// --link symlink at it, as a USB board unplugged and plugged back in.
#pragma once
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "ahrs/hal/hal.hpp"
#include "faults.hpp"
#include "pty.hpp"

namespace ahrs::emu {

inline constexpr size_t kTxCapacity = 4096;
inline constexpr size_t kRxCapacity = 4096;

struct LinkCounters {
  uint64_t rx_bytes = 0;  // read from the pty (before faults)
  uint64_t tx_bytes = 0;  // written to the pty (after faults)
  uint64_t tx_refused = 0;  // bytes the App offered while the queue was full
  uint32_t hangups = 0;
};

class LinkUart final : public ahrs::app::Uart {
 public:
  // The pty must be open. on_reconnect(new slave path) is called after a hang-up's reopen.
  LinkUart(Pty& pty, const FaultSpec& faults, uint64_t seed,
           std::function<void(const std::string&)> on_reconnect = {});

  size_t read(uint8_t* buf, size_t max) override;
  size_t write(const uint8_t* buf, size_t n) override;

  // Moves bytes between the queues and the pty, and runs the hang-up schedule. now_s: wall
  // seconds since the emulator started.
  void service(double now_s);

  // For the main loop's poll(): the fd to watch (-1 while hung up), whether to wait for POLLOUT,
  // and the next time something is due without I/O (a stall ending, the hang-up schedule).
  int fd() const { return pty_.is_open() ? pty_.master_fd() : -1; }
  bool wants_write() const { return !tx_.bytes.empty() && now_ >= tx_until_; }
  double next_deadline() const;

  const LinkCounters& counters() const { return counters_; }
  const FaultCounters& rx_faults() const { return rx_faults_.counters(); }
  const FaultCounters& tx_faults() const { return tx_faults_.counters(); }

 private:
  // A queue of bytes with stall marks: (byte index, seconds).
  struct Queue {
    std::deque<uint8_t> bytes;
    std::deque<std::pair<uint64_t, double>> stalls;
    uint64_t popped = 0;
    void clear() {
      bytes.clear();
      stalls.clear();
      popped = 0;
    }
  };
  void push(Queue& q, FaultChannel& f, uint8_t b);
  // True when the front byte may go now; starts a pending stall (until) otherwise.
  bool ready(Queue& q, double& until);

  Pty& pty_;
  FaultSpec spec_;
  FaultChannel rx_faults_;
  FaultChannel tx_faults_;
  std::function<void(const std::string&)> on_reconnect_;
  Queue rx_;
  Queue tx_;
  double rx_until_ = 0.0;
  double tx_until_ = 0.0;
  double now_ = 0.0;
  bool hung_up_ = false;
  bool hangup_done_ = false;
  double reopen_at_ = 0.0;
  std::vector<uint8_t> scratch_;
  LinkCounters counters_{};
};

}  // namespace ahrs::emu
