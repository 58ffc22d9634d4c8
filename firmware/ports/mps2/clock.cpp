#include "clock.hpp"

#include "regs.hpp"

namespace ahrs::mps2 {
namespace {

Mps2Clock* g_clock = nullptr;  // for the wrap interrupt handler

volatile uint32_t& timer0(uintptr_t offset) { return reg(timer::kTimer0 + offset); }
volatile uint32_t& timer1(uintptr_t offset) { return reg(timer::kTimer1 + offset); }

}  // namespace

void Mps2Clock::start() {
  g_clock = this;
  // Timer 0: free-running, 2^32-tick period (RELOAD + 1). Writing RELOAD also loads VALUE,
  // which is then set close to the first wrap (see the header).
  timer0(timer::kCtrl) = 0;
  timer0(timer::kReload) = 0xFFFFFFFFu;
  timer0(timer::kValue) = kFirstWrapTicks - 1;
  timer0(timer::kIntStatus) = timer::kInt;
  high_ = 0;
  origin_ = 0xFFFFFFFFu - (kFirstWrapTicks - 1);
  nvic_clear_pending(irq::kTimer0);
  nvic_enable(irq::kTimer0);
  timer0(timer::kCtrl) = timer::kCtrlEnable | timer::kCtrlIntEnable;

  // Timer 1: the 1 ms wake-up tick.
  timer1(timer::kCtrl) = 0;
  timer1(timer::kReload) = kWakeTicks - 1;
  timer1(timer::kIntStatus) = timer::kInt;
  nvic_clear_pending(irq::kTimer1);
  nvic_enable(irq::kTimer1);
  timer1(timer::kCtrl) = timer::kCtrlEnable | timer::kCtrlIntEnable;
}

uint64_t Mps2Clock::ticks() {
  CriticalSection cs;
  uint32_t high = high_;
  uint32_t value = timer0(timer::kValue);
  if ((timer0(timer::kIntStatus) & timer::kInt) != 0) {
    // A wrap whose interrupt has not run yet (masked here, or about to be taken). The first
    // read may predate it; the second certainly follows it.
    value = timer0(timer::kValue);
    ++high;
  }
  const uint64_t count = (static_cast<uint64_t>(high) << 32) | (0xFFFFFFFFu - value);
  return count - origin_;
}

void Mps2Clock::on_wrap_interrupt() {
  timer0(timer::kIntStatus) = timer::kInt;
  high_ = high_ + 1;
}

}  // namespace ahrs::mps2

// Vector table entries (startup.cpp).
extern "C" void timer0_irq() { ahrs::mps2::g_clock->on_wrap_interrupt(); }
extern "C" void timer1_irq() {
  ahrs::mps2::reg(ahrs::mps2::timer::kTimer1 + ahrs::mps2::timer::kIntStatus) =
      ahrs::mps2::timer::kInt;
}
