// The STM32F405 registers this port uses, named as the reference manual RM0090 names them
// (section numbers in brackets), and its interrupt numbers. Only what the port touches.
//   0x08000000  1 MB flash (sectors 0-3 16 KB, 4 64 KB, 5-11 128 KB) [3.3]
//   0x20000000  128 KB SRAM (112 KB SRAM1 + 16 KB SRAM2); the 64 KB CCM at 0x10000000 is unused
//   0x40011000  USART1 (APB2), 0x40020000 GPIOA, 0x40023800 RCC, 0x40023C00 flash interface
#pragma once
#include <cstdint>

#include "cortex_m.hpp"

namespace ahrs::stm32 {

using port::CriticalSection;
using port::irq_restore;
using port::irq_save;
using port::nvic_clear_pending;
using port::nvic_enable;
using port::nvic_set_pending;
using port::reg;

inline constexpr uint32_t kHsiHz = 16000000;
inline constexpr uint32_t kSysClockHz = 168000000;

// Reset and clock control [6.3].
namespace rcc {
inline constexpr uintptr_t kBase = 0x40023800;
inline constexpr uintptr_t kCr = kBase + 0x00;
inline constexpr uintptr_t kPllCfgr = kBase + 0x04;
inline constexpr uintptr_t kCfgr = kBase + 0x08;
inline constexpr uintptr_t kAhb1Enr = kBase + 0x30;
inline constexpr uintptr_t kApb1Enr = kBase + 0x40;
inline constexpr uintptr_t kApb2Enr = kBase + 0x44;
inline constexpr uint32_t kCrHsiOn = 1u << 0;
inline constexpr uint32_t kCrHsiRdy = 1u << 1;
inline constexpr uint32_t kCrHseOn = 1u << 16;
inline constexpr uint32_t kCrHseRdy = 1u << 17;
inline constexpr uint32_t kCrPllOn = 1u << 24;
inline constexpr uint32_t kCrPllRdy = 1u << 25;
inline constexpr uint32_t kPllCfgrSrcHse = 1u << 22;
inline constexpr uint32_t kCfgrSwMask = 3u << 0;
inline constexpr uint32_t kCfgrSwHsi = 0;
inline constexpr uint32_t kCfgrSwPll = 2;
inline constexpr uint32_t kCfgrSwsMask = 3u << 2;
inline constexpr uint32_t kCfgrSwsPll = 2u << 2;
inline constexpr uint32_t kCfgrPpre1Div4 = 5u << 10;  // APB1 = HCLK / 4 (42 MHz at most)
inline constexpr uint32_t kCfgrPpre2Div2 = 4u << 13;  // APB2 = HCLK / 2 (84 MHz at most)
inline constexpr uint32_t kAhb1EnrGpioA = 1u << 0;
inline constexpr uint32_t kAhb1EnrGpioB = 1u << 1;
inline constexpr uint32_t kApb1EnrI2c1 = 1u << 21;
inline constexpr uint32_t kApb1EnrPwr = 1u << 28;
inline constexpr uint32_t kApb2EnrUsart1 = 1u << 4;
inline constexpr uint32_t kApb2EnrSpi1 = 1u << 12;
}  // namespace rcc

// Power controller [5.4]: voltage scale 1 is needed above 144 MHz.
namespace pwr {
inline constexpr uintptr_t kCr = 0x40007000;
inline constexpr uint32_t kCrVos = 1u << 14;
}  // namespace pwr

// Embedded flash interface [3.9].
namespace flash {
inline constexpr uintptr_t kBase = 0x40023C00;
inline constexpr uintptr_t kAcr = kBase + 0x00;
inline constexpr uintptr_t kKeyr = kBase + 0x04;
inline constexpr uintptr_t kSr = kBase + 0x0C;
inline constexpr uintptr_t kCr = kBase + 0x10;
inline constexpr uint32_t kAcrLatencyMask = 7u << 0;
inline constexpr uint32_t kAcrPrften = 1u << 8;
inline constexpr uint32_t kAcrIcen = 1u << 9;
inline constexpr uint32_t kAcrDcen = 1u << 10;
// Wait states for 150-168 MHz at 2.7-3.6 V [3.5.1, table 10].
inline constexpr uint32_t kLatency168MHz = 5;
}  // namespace flash

// GPIO [8.4]: one port's registers.
namespace gpio {
inline constexpr uintptr_t kGpioA = 0x40020000;
inline constexpr uintptr_t kGpioB = 0x40020400;
inline constexpr uintptr_t kModer = 0x00;
inline constexpr uintptr_t kOtyper = 0x04;
inline constexpr uintptr_t kOspeedr = 0x08;
inline constexpr uintptr_t kPupdr = 0x0C;
inline constexpr uintptr_t kBsrr = 0x18;  // low half sets a pin, high half resets it
inline constexpr uintptr_t kAfrl = 0x20;  // alternate function of pins 0-7
inline constexpr uintptr_t kAfrh = 0x24;  // alternate function of pins 8-15
inline constexpr uint32_t kModeOutput = 1;
inline constexpr uint32_t kModeAlternate = 2;
inline constexpr uint32_t kPullUp = 1;
inline constexpr uint32_t kSpeedHigh = 2;
// Alternate functions [datasheet DS8626, table 9].
inline constexpr uint32_t kAfI2c1 = 4;
inline constexpr uint32_t kAfSpi1 = 5;
inline constexpr uint32_t kAfUsart1 = 7;
}  // namespace gpio

// USART [30.6].
namespace usart {
inline constexpr uintptr_t kUsart1 = 0x40011000;
inline constexpr uintptr_t kSr = 0x00;
inline constexpr uintptr_t kDr = 0x04;
inline constexpr uintptr_t kBrr = 0x08;
inline constexpr uintptr_t kCr1 = 0x0C;
inline constexpr uintptr_t kCr3 = 0x14;
inline constexpr uint32_t kSrOre = 1u << 3;
inline constexpr uint32_t kSrRxne = 1u << 5;
inline constexpr uint32_t kSrTxe = 1u << 7;
inline constexpr uint32_t kCr1Re = 1u << 2;
inline constexpr uint32_t kCr1Te = 1u << 3;
inline constexpr uint32_t kCr1Rxneie = 1u << 5;
inline constexpr uint32_t kCr1Txeie = 1u << 7;
inline constexpr uint32_t kCr1Ue = 1u << 13;
inline constexpr uint32_t kCr1Over8 = 1u << 15;
}  // namespace usart

// I²C (the F4's I²C v1) [27.6].
namespace i2c {
inline constexpr uintptr_t kI2c1 = 0x40005400;
inline constexpr uintptr_t kCr1 = 0x00;
inline constexpr uintptr_t kCr2 = 0x04;
inline constexpr uintptr_t kDr = 0x10;
inline constexpr uintptr_t kSr1 = 0x14;
inline constexpr uintptr_t kSr2 = 0x18;
inline constexpr uintptr_t kCcr = 0x1C;
inline constexpr uintptr_t kTrise = 0x20;
inline constexpr uint32_t kCr1Pe = 1u << 0;
inline constexpr uint32_t kCr1Start = 1u << 8;
inline constexpr uint32_t kCr1Stop = 1u << 9;
inline constexpr uint32_t kCr1Ack = 1u << 10;
inline constexpr uint32_t kCr1Swrst = 1u << 15;
inline constexpr uint32_t kSr1Sb = 1u << 0;
inline constexpr uint32_t kSr1Addr = 1u << 1;
inline constexpr uint32_t kSr1Btf = 1u << 2;
inline constexpr uint32_t kSr1Rxne = 1u << 6;
inline constexpr uint32_t kSr1Txe = 1u << 7;
inline constexpr uint32_t kSr1Berr = 1u << 8;
inline constexpr uint32_t kSr1Arlo = 1u << 9;
inline constexpr uint32_t kSr1Af = 1u << 10;
}  // namespace i2c

// SPI [28.5].
namespace spi {
inline constexpr uintptr_t kSpi1 = 0x40013000;
inline constexpr uintptr_t kCr1 = 0x00;
inline constexpr uintptr_t kSr = 0x08;
inline constexpr uintptr_t kDr = 0x0C;
inline constexpr uint32_t kCr1Cpha = 1u << 0;
inline constexpr uint32_t kCr1Cpol = 1u << 1;
inline constexpr uint32_t kCr1Mstr = 1u << 2;
inline constexpr uint32_t kCr1BrDiv128 = 6u << 3;
inline constexpr uint32_t kCr1Spe = 1u << 6;
inline constexpr uint32_t kCr1Ssi = 1u << 8;
inline constexpr uint32_t kCr1Ssm = 1u << 9;
inline constexpr uint32_t kSrRxne = 1u << 0;
inline constexpr uint32_t kSrTxe = 1u << 1;
inline constexpr uint32_t kSrBsy = 1u << 7;
}  // namespace spi

// Interrupt numbers (NVIC lines) [12.2, table 61].
namespace irq {
inline constexpr uint32_t kUsart1 = 37;
inline constexpr uint32_t kCount = 82;
}  // namespace irq

}  // namespace ahrs::stm32
