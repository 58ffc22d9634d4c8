// Device time from CMSDK timer 0, and the main loop's wake-up tick from timer 1.
//
// Timer 0 counts down at 25 MHz and reloads 0xFFFFFFFF, so it wraps every 2^32 ticks (171.8 s);
// SysTick, with 24 bits, would wrap every 0.67 s. The wrap interrupt counts the upper 32 bits,
// and now_us() combines both under masked interrupts: when a wrap has happened but its
// interrupt is still pending, the count is read again and the pending wrap is added, so the
// 64-bit tick count never steps back. The timer is started 2^24 ticks (0.67 s) before its
// first wrap, so every boot crosses a wrap early and the extension is exercised on every run
// rather than once per 172 s; device time still starts at 0.
//
// Under QEMU with -icount shift=3 the guest executes one instruction per 2^3 ns of virtual time,
// so one 40 ns tick is exactly 5 instructions and 1 µs of device time is exactly 125
// instructions while the CPU does not sleep.
//
// Timer 1 interrupts every 1 ms. It does nothing but end the WFI of an idle main loop, so
// samples (at most 1000 Hz) are taken on time; with -icount sleep=off, QEMU skips the idle
// time in between at once.
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"

namespace ahrs::mps2 {

inline constexpr uint32_t kTicksPerUs = 25;
inline constexpr uint32_t kFirstWrapTicks = 1u << 24;
inline constexpr uint32_t kWakeTicks = 25000;  // 1 ms

class Mps2Clock final : public ahrs::app::Clock {
 public:
  // Starts both timers and enables their interrupts. One instance only (see uart.hpp).
  void start();

  uint64_t now_us() override { return ticks() / kTicksPerUs; }
  // 25 MHz ticks since start().
  uint64_t ticks();
  uint32_t wraps() const { return high_; }

  void on_wrap_interrupt();

 private:
  volatile uint32_t high_ = 0;  // wraps of timer 0 counted so far
  uint64_t origin_ = 0;         // the 64-bit count at start()
};

}  // namespace ahrs::mps2
