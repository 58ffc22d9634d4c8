#include "speed_clock.hpp"

namespace ahrs::emu {

SpeedClock::SpeedClock(double speed) : speed_(speed), start_(Steady::now()) {}

double SpeedClock::wall_s() const {
  return std::chrono::duration<double>(Steady::now() - start_).count();
}

uint64_t SpeedClock::now_us() {
  const auto wall_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Steady::now() - start_).count();
  const double scaled = static_cast<double>(wall_ns) * 1e-3 * speed_;
  uint64_t t = static_cast<uint64_t>(scaled);
  t = t > slip_us_ ? t - slip_us_ : 0;
  if (t < last_) t = last_;  // monotonic whatever the rounding
  if (t > turn_start_ + kMaxStepUs) {
    slip_us_ += t - (turn_start_ + kMaxStepUs);
    t = turn_start_ + kMaxStepUs;
  }
  last_ = t;
  return t;
}

void SpeedClock::tick() { turn_start_ = now_us(); }

}  // namespace ahrs::emu
