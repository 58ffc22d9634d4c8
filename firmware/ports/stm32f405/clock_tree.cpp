#include "clock_tree.hpp"

#include "regs.hpp"

namespace ahrs::stm32 {
namespace {

bool wait_set(uintptr_t address, uint32_t mask, uint32_t value) {
  for (uint32_t i = 0; i < kReadyPolls; ++i)
    if ((reg(address) & mask) == value) return true;
  return false;
}

// Back to the HSI with undivided buses, PLL and HSE off: the state after reset.
ClockTree fall_back(ClockFault why) {
  reg(rcc::kCr) |= rcc::kCrHsiOn;
  (void)wait_set(rcc::kCr, rcc::kCrHsiRdy, rcc::kCrHsiRdy);
  reg(rcc::kCfgr) = rcc::kCfgrSwHsi;
  (void)wait_set(rcc::kCfgr, rcc::kCfgrSwsMask, 0);
  reg(rcc::kCr) &= ~(rcc::kCrPllOn | rcc::kCrHseOn);
  return {kHsiHz, kHsiHz, kHsiHz, why};
}

}  // namespace

ClockTree clock_tree_start() {
  // Scale 1 regulator, needed above 144 MHz (its clock first).
  reg(rcc::kApb1Enr) |= rcc::kApb1EnrPwr;
  reg(pwr::kCr) |= pwr::kCrVos;

  reg(rcc::kCr) |= rcc::kCrHseOn;
  if (!wait_set(rcc::kCr, rcc::kCrHseRdy, rcc::kCrHseRdy)) return fall_back(ClockFault::hse_not_ready);

  // PLL input 1 MHz (M = HSE in MHz), VCO 336 MHz (N), SYSCLK = VCO / 2 (P), 48 MHz = VCO / 7 (Q).
  constexpr uint32_t m = kHseHz / 1000000, n = 336, p_bits = 0 /* P = 2 */, q = 7;
  reg(rcc::kPllCfgr) = m | (n << 6) | (p_bits << 16) | rcc::kPllCfgrSrcHse | (q << 24);
  reg(rcc::kCr) |= rcc::kCrPllOn;
  if (!wait_set(rcc::kCr, rcc::kCrPllRdy, rcc::kCrPllRdy)) return fall_back(ClockFault::pll_not_ready);

  // The wait states must be in force before the clock rises [3.5.1]: read back to be sure.
  reg(flash::kAcr) = flash::kLatency168MHz | flash::kAcrPrften | flash::kAcrIcen | flash::kAcrDcen;
  if ((reg(flash::kAcr) & flash::kAcrLatencyMask) != flash::kLatency168MHz)
    return fall_back(ClockFault::flash_latency);

  reg(rcc::kCfgr) = rcc::kCfgrPpre1Div4 | rcc::kCfgrPpre2Div2 | rcc::kCfgrSwPll;
  if (!wait_set(rcc::kCfgr, rcc::kCfgrSwsMask, rcc::kCfgrSwsPll)) return fall_back(ClockFault::no_switch);
  return {kSysClockHz, kSysClockHz / 4, kSysClockHz / 2, ClockFault::none};
}

const char* clock_fault_text(ClockFault f) {
  switch (f) {
    case ClockFault::none:
      return "hse-pll 168 MHz";
    case ClockFault::hse_not_ready:
      return "hsi 16 MHz: hse not ready";
    case ClockFault::pll_not_ready:
      return "hsi 16 MHz: pll not ready";
    case ClockFault::flash_latency:
      return "hsi 16 MHz: flash wait states not taken";
    case ClockFault::no_switch:
      return "hsi 16 MHz: no switch to pll";
  }
  return "?";
}

}  // namespace ahrs::stm32
