#include "ahrs/app/sampler.hpp"

namespace ahrs::app {

bool Sampler::set_rate(uint32_t rate_hz, uint64_t now_us) {
  if (rate_hz < kMinRateHz || rate_hz > kMaxRateHz) return false;
  rate_hz_ = rate_hz;
  t0_us_ = now_us;
  next_k_ = 0;
  return true;
}

// Exact: k·10^6 / rate, floored, needs no accumulated rounding.
uint64_t Sampler::tick_time(uint64_t k) const { return t0_us_ + (k * 1000000u) / rate_hz_; }

bool Sampler::due(uint64_t now_us, Tick& tick) {
  uint64_t t = tick_time(next_k_);
  if (t > now_us) return false;
  tick.skipped = 0;
  if (now_us - t > kMaxCatchUpUs) {
    // Jump to the newest tick not after now_us.
    const uint64_t k_now = ((now_us - t0_us_) * rate_hz_) / 1000000u;
    tick.skipped = static_cast<uint32_t>(k_now - next_k_);
    skipped_ += tick.skipped;
    next_k_ = k_now;
    t = tick_time(next_k_);
  }
  tick.time_us = t;
  ++next_k_;
  return true;
}

}  // namespace ahrs::app
