// Device time of the emulated board: wall time since start × speed (--speed X).
//
// One guard: device time advances at most kMaxStepUs between two calls of tick() (once per main
// loop turn). When the host starves the emulator of CPU (a loaded CI machine), the board's
// clock then pauses, as under a debugger, instead of jumping ahead by seconds: a jump would
// make the firmware skip samples (it drops ticks more than 0.2 s late), which is a fault of the
// host, not of the board. The lag is kept (device time never runs faster to catch up) and
// counted.
#pragma once
#include <chrono>
#include <cstdint>

#include "ahrs/app/cal_job.hpp"
#include "ahrs/hal/hal.hpp"

namespace ahrs::emu {

// The firmware's bound on one main-loop turn (cal_job.hpp): its progress reports rely on it.
inline constexpr uint64_t kMaxStepUs = ahrs::app::kMaxTurnUs;

class SpeedClock final : public ahrs::app::Clock {
 public:
  explicit SpeedClock(double speed);

  uint64_t now_us() override;
  // Once per main-loop turn: the reference for the kMaxStepUs limit.
  void tick();

  double speed() const { return speed_; }
  // Wall seconds since start.
  double wall_s() const;
  // Device time at the last tick().
  uint64_t turn_start_us() const { return turn_start_; }
  // Device microseconds lost to starvation so far.
  uint64_t slipped_us() const { return slip_us_; }

 private:
  using Steady = std::chrono::steady_clock;
  double speed_;
  Steady::time_point start_;
  uint64_t last_ = 0;
  uint64_t turn_start_ = 0;
  uint64_t slip_us_ = 0;
};

}  // namespace ahrs::emu
