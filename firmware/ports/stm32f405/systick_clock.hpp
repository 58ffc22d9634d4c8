// Device time from SysTick, extended to 64 bits, and the main loop's 1 ms wake-up tick.
//
// SysTick counts the core clock (HCLK) down from LOAD and interrupts every 1 ms; the interrupt
// counts the periods, and now_us() combines the count with the current value under masked
// interrupts: when a reload has happened but its interrupt is still pending (PENDSTSET), the
// value is read again and the pending period added, so device time never steps back. SysTick
// is used rather than a 32-bit timer because QEMU models it correctly (TIM2-5's counters do not
// wrap at ARR there), so the same driver runs on silicon and under QEMU.
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"

namespace ahrs::stm32 {

class SysTickClock final : public ahrs::app::Clock {
 public:
  // Starts SysTick at core_hz (a whole number of MHz) with a 1 ms period. One instance only:
  // the interrupt handler reaches it through a pointer the port keeps.
  void start(uint32_t core_hz);

  uint64_t now_us() override { return ticks() / ticks_per_us_; }
  // Core-clock ticks since start().
  uint64_t ticks();

  void on_tick_interrupt() { periods_ = periods_ + 1; }

 private:
  volatile uint64_t periods_ = 0;
  uint32_t period_ticks_ = 0;
  uint32_t ticks_per_us_ = 1;
};

}  // namespace ahrs::stm32
