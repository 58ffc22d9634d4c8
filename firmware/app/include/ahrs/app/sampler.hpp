// The sampling scheduler: decides when the sensors are read, from device time alone.
//
// Sample k is due at t0 + k·period (integer microseconds, remainder carried so that e.g. 30 Hz
// does not drift). poll() may come late (a GA slice, a slow host loop): the missed ticks are
// taken one by one at their own scheduled times, so streams stay gap-free and evenly spaced in
// device time; only when the loop falls more than kMaxCatchUpUs behind are ticks skipped (and
// counted), since a sample that old is of no use to anyone.
// (The emulator, running device time faster than wall time, relies on the catch-up.)
#pragma once
#include <cstdint>

namespace ahrs::app {

inline constexpr uint32_t kDefaultRateHz = 100;
inline constexpr uint32_t kMinRateHz = 1;
inline constexpr uint32_t kMaxRateHz = 1000;
inline constexpr uint64_t kMaxCatchUpUs = 500000;  // 0.5 s

class Sampler {
 public:
  // Restarts the schedule at rate_hz (kMinRateHz..kMaxRateHz) from now_us; false when out of range.
  [[nodiscard]] bool set_rate(uint32_t rate_hz, uint64_t now_us);
  uint32_t rate_hz() const { return rate_hz_; }

  struct Tick {
    uint64_t time_us;  // scheduled device time of this sample
    uint32_t skipped;  // ticks dropped just before this one (the sequence jumps by as many)
  };
  // When a sample is due at or before now_us, returns true with its tick and advances.
  bool due(uint64_t now_us, Tick& tick);

  uint32_t skipped() const { return skipped_; }  // ticks dropped because the loop lagged

 private:
  uint64_t tick_time(uint64_t k) const;

  uint32_t rate_hz_ = kDefaultRateHz;
  uint64_t t0_us_ = 0;
  uint64_t next_k_ = 0;
  uint32_t skipped_ = 0;
};

}  // namespace ahrs::app
