// The clock tree at boot [RM0090 6.2]: HSE (a crystal of kHseHz, a build option) → PLL →
// SYSCLK 168 MHz, AHB 168 MHz, APB1 42 MHz, APB2 84 MHz, with 5 flash wait states. Every wait
// for a ready flag is bounded; when one does not come (no crystal, a dead PLL, a flash interface
// that does not take the wait states), the MCU stays on (or goes back to) the 16 MHz HSI with
// all buses undivided, and the result says which step failed, for the console and for `info`.
#pragma once
#include <cstdint>

namespace ahrs::stm32 {

#ifndef AHRS_STM32_HSE_HZ
#define AHRS_STM32_HSE_HZ 8000000
#endif
inline constexpr uint32_t kHseHz = AHRS_STM32_HSE_HZ;
static_assert(kHseHz % 1000000 == 0 && kHseHz >= 4000000 && kHseHz <= 26000000,
              "HSE must be a whole number of MHz in 4..26 (RM0090 6.2.1)");

// Polls of a ready flag before giving up: the HSE's start-up is specified at 2 ms and ST's own
// code waits 100 ms; this many polls take at least ~60 ms at 16 MHz.
inline constexpr uint32_t kReadyPolls = 200000;

enum class ClockFault : uint8_t { none, hse_not_ready, pll_not_ready, flash_latency, no_switch };

struct ClockTree {
  uint32_t sysclk_hz;  // = HCLK, the core's and SysTick's clock
  uint32_t pclk1_hz;   // I²C1's clock
  uint32_t pclk2_hz;   // USART1's and SPI1's clock
  ClockFault fault;    // none: running from the PLL
};

// Sets up the clock tree as described above; returns what it achieved.
ClockTree clock_tree_start();

// "hse-pll 168 MHz" or e.g. "hsi 16 MHz: hse not ready".
const char* clock_fault_text(ClockFault f);

}  // namespace ahrs::stm32
