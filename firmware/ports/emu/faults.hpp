// Link and board faults of ahrs-emu (--fault SPEC), documented in README.md:
//
//   SPEC := ITEM[,ITEM]...
//   flip=P  drop=P  garbage=P      per byte: flip one bit / lose the byte / insert 1-8 random
//                                  bytes before it (P a probability in [0, 1])
//   delay=P:DURATION               per byte: the link stalls for DURATION before this byte
//   hangup=DURATION[:DURATION]     after the first DURATION (wall time from start) the pty is
//                                  closed and, after the second (default 1s), reopened
//   dir=both|rx|tx                 which direction the per-byte faults hit (rx = host to board)
//   power-loss-store=N             power fails during the N-th calibration store (N >= 1)
//   power-loss-cal-start=N         power fails as the N-th calibration run starts, before the
//                                  board's ack leaves (N >= 1)
//   wrong-result                   one gene of every on-device result is changed after the run
//
// DURATION is a number with a unit: us, ms or s ("50ms", "1.5s"). Link times are wall time: the
// wire is real even when the board's clock runs faster (--speed).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ahrs/core/pcg32.hpp"

namespace ahrs::emu {

struct FaultSpec {
  double flip = 0.0;
  double drop = 0.0;
  double garbage = 0.0;
  double delay = 0.0;
  double delay_s = 0.0;
  bool rx = true;  // host to board
  bool tx = true;  // board to host
  double hangup_after_s = -1.0;  // < 0: no hang-up
  double hangup_down_s = 1.0;
  uint32_t power_loss_store = 0;  // 0: none
  uint32_t power_loss_cal_start = 0;  // 0: none
  bool wrong_result = false;

  bool any_byte_fault() const { return flip > 0 || drop > 0 || garbage > 0 || delay > 0; }
};

// Throws std::invalid_argument("fault item 'x=...': reason") for the first bad item.
FaultSpec parse_fault_spec(const std::string& spec);

// Parses "50ms", "2s", "100us" into seconds; throws std::invalid_argument.
double parse_duration(const std::string& text);

// What the per-byte faults did, for the exit summary.
struct FaultCounters {
  uint64_t bytes = 0;
  uint64_t flipped = 0;
  uint64_t dropped = 0;
  uint64_t garbage = 0;  // bytes inserted
  uint64_t delays = 0;
};

// The per-byte faults of one direction. Deterministic for a given seed and byte sequence.
class FaultChannel {
 public:
  FaultChannel(const FaultSpec& spec, bool enabled, uint64_t seed, uint64_t stream);

  // Appends what the wire delivers for byte b to out. Returns the stall (seconds) to apply
  // before these bytes, 0 for none.
  double pass(uint8_t b, std::vector<uint8_t>& out);

  const FaultCounters& counters() const { return counters_; }

 private:
  bool chance(double p);

  FaultSpec spec_;
  bool enabled_;
  ahrs::core::Pcg32 rng_;
  FaultCounters counters_{};
};

}  // namespace ahrs::emu
