// Reports the stack's high-water mark (stack.hpp) on the console whenever it grows, and stops the
// image when the stack overflowed. The main loop calls check() only while idle, so the scan never
// runs inside a measured GA phase; the paint keeps the GA's deepest use for the next look.
#pragma once
#include <cstdint>

#include "console.hpp"
#include "port_hooks.hpp"
#include "stack.hpp"

namespace ahrs::port {

class StackWatch {
 public:
  static constexpr uint64_t kPeriodUs = 1000000;  // once a second of device time

  void check(uint64_t now_us) {
    if (now_us < next_us_) return;
    next_us_ = now_us + kPeriodUs;
    if (stack_overflowed()) {
      Line().text("stack overflow: all ").dec(stack_size()).text(" bytes used").emit();
      halt(false);
    }
    const uint32_t used = stack_high_water();
    if (used > reported_) {
      reported_ = used;
      Line().text("stack high-water ").dec(used).text(" of ").dec(stack_size()).text(" bytes").emit();
    }
  }

 private:
  uint64_t next_us_ = 0;
  uint32_t reported_ = 0;
};

}  // namespace ahrs::port
