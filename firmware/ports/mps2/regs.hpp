// Memory-mapped registers of QEMU's mps2-an386 board (ARM MPS2 FPGA image AN386: Cortex-M4 with
// FPU) that this port uses, and the NVIC interrupt numbers they raise. Addresses from the AN386
// application note's memory map, as QEMU's hw/arm/mps2.c implements it:
//   0x00000000  4 MB ZBT SSRAM1 (code; the image's "flash")
//   0x20000000  4 MB ZBT SSRAM2/3 (data)
//   0x40000000  CMSDK APB timer 0 (IRQ 8), 0x40001000 timer 1 (IRQ 9), both clocked at 25 MHz
//   0x40004000  CMSDK APB UART 0 (RX IRQ 0, TX IRQ 1, overruns of UARTs 0-2 ORed on IRQ 12)
//   0xE000E000  System Control Space (NVIC, SCB, CPACR)
#pragma once
#include <cstdint>

#include "cortex_m.hpp"

namespace ahrs::mps2 {

inline constexpr uint32_t kSysClockHz = 25000000;  // PCLK of the APB timers and UARTs

// CMSDK APB UART (ARM DDI 0479C, section 4.3).
namespace uart {
inline constexpr uintptr_t kUart0 = 0x40004000;
inline constexpr uintptr_t kData = 0x000;
inline constexpr uintptr_t kState = 0x004;      // read: status; write 1: clear overrun bits
inline constexpr uintptr_t kCtrl = 0x008;
inline constexpr uintptr_t kIntStatus = 0x00C;  // read: status; write 1: clear (INTCLEAR)
inline constexpr uintptr_t kBaudDiv = 0x010;
inline constexpr uint32_t kStateTxFull = 1u << 0;
inline constexpr uint32_t kStateRxFull = 1u << 1;
inline constexpr uint32_t kStateTxOverrun = 1u << 2;
inline constexpr uint32_t kStateRxOverrun = 1u << 3;
inline constexpr uint32_t kCtrlTxEnable = 1u << 0;
inline constexpr uint32_t kCtrlRxEnable = 1u << 1;
inline constexpr uint32_t kCtrlTxIntEnable = 1u << 2;
inline constexpr uint32_t kCtrlRxIntEnable = 1u << 3;
inline constexpr uint32_t kCtrlRxOverrunIntEnable = 1u << 5;
inline constexpr uint32_t kIntTx = 1u << 0;
inline constexpr uint32_t kIntRx = 1u << 1;
inline constexpr uint32_t kIntTxOverrun = 1u << 2;
inline constexpr uint32_t kIntRxOverrun = 1u << 3;
}  // namespace uart

// CMSDK APB timer (ARM DDI 0479C, section 4.4): a 32-bit down-counter at PCLK that reloads from
// RELOAD after reaching 0 (period RELOAD + 1 ticks) and then raises its interrupt.
namespace timer {
inline constexpr uintptr_t kTimer0 = 0x40000000;
inline constexpr uintptr_t kTimer1 = 0x40001000;
inline constexpr uintptr_t kCtrl = 0x000;
inline constexpr uintptr_t kValue = 0x004;
inline constexpr uintptr_t kReload = 0x008;
inline constexpr uintptr_t kIntStatus = 0x00C;  // read: status; write 1: clear (INTCLEAR)
inline constexpr uint32_t kCtrlEnable = 1u << 0;
inline constexpr uint32_t kCtrlIntEnable = 1u << 3;
inline constexpr uint32_t kInt = 1u << 0;
}  // namespace timer

// Interrupt numbers (NVIC lines) of the AN386 image.
namespace irq {
inline constexpr uint32_t kUart0Rx = 0;
inline constexpr uint32_t kUart0Tx = 1;
inline constexpr uint32_t kTimer0 = 8;
inline constexpr uint32_t kTimer1 = 9;
inline constexpr uint32_t kUartOverrun = 12;
inline constexpr uint32_t kCount = 32;  // lines QEMU gives the AN386's NVIC
}  // namespace irq

// The core's registers, the NVIC and interrupt masking are those of every Cortex-M4 port.
using port::CriticalSection;
using port::irq_restore;
using port::irq_save;
using port::nvic_clear_pending;
using port::nvic_enable;
using port::nvic_set_pending;
using port::reg;

}  // namespace ahrs::mps2
