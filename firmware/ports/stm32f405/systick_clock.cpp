#include "systick_clock.hpp"

#include "regs.hpp"

namespace ahrs::stm32 {
namespace {

SysTickClock* g_clock = nullptr;  // for the interrupt handler, which takes no argument

}  // namespace

void SysTickClock::start(uint32_t core_hz) {
  g_clock = this;
  ticks_per_us_ = core_hz / 1000000;
  period_ticks_ = core_hz / 1000;
  periods_ = 0;
  namespace scs = port::scs;
  reg(scs::kSysTickCtrl) = 0;
  reg(scs::kSysTickLoad) = period_ticks_ - 1;
  reg(scs::kSysTickVal) = 0;  // any write clears the count: the first period is a full one
  reg(scs::kIcsr) = scs::kIcsrPendStClr;
  reg(scs::kSysTickCtrl) = scs::kSysTickClkCore | scs::kSysTickIntEnable | scs::kSysTickEnable;
  // The cleared counter loads LOAD at the next tick (without an interrupt); until then VAL
  // reads 0, which now_us() would take for the end of a period. A few polls pass that tick.
  for (uint32_t i = 0; i < 1000 && reg(scs::kSysTickVal) == 0; ++i) {
  }
}

uint64_t SysTickClock::ticks() {
  namespace scs = port::scs;
  CriticalSection cs;
  uint64_t periods = periods_;
  uint32_t value = reg(scs::kSysTickVal);
  if ((reg(scs::kIcsr) & scs::kIcsrPendStSet) != 0) {
    // A reload whose interrupt has not run yet (masked here): the first read may predate it,
    // the second certainly follows it.
    value = reg(scs::kSysTickVal);
    ++periods;
  }
  return periods * period_ticks_ + (period_ticks_ - 1 - value);
}

}  // namespace ahrs::stm32

// Vector table entry (startup.cpp).
extern "C" void systick_irq() { ahrs::stm32::g_clock->on_tick_interrupt(); }
