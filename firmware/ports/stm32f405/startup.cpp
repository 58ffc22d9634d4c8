// The vector table of the STM32F405 image: initial stack pointer, reset and the system
// exceptions (handlers in firmware/ports/common/startup.cpp), SysTick, and the 82 interrupt lines
// [RM0090 12.2, table 61], of which only USART1's is used.
#include <cstdint>

#include "regs.hpp"

extern "C" {
extern uint32_t __stack_end__[];
void Reset_Handler();
void fault_entry();
void unexpected_irq();
void systick_irq();
void usart1_irq();
}

namespace {

using Handler = void (*)();
constexpr uint32_t kCoreVectors = 16;

// The initial stack pointer as a data pointer (an implicit conversion, so the table is a constant
// the linker fills in), then the handlers.
struct VectorTable {
  const void* initial_sp;
  Handler handlers[kCoreVectors - 1 + ahrs::stm32::irq::kCount];
};

constexpr VectorTable make_table() {
  VectorTable t{__stack_end__, {}};
  Handler* h = t.handlers;  // h[i] is exception i + 1
  h[0] = Reset_Handler;
  for (uint32_t e = 2; e <= 6; ++e) h[e - 1] = fault_entry;  // NMI, HardFault, MemManage, Bus, Usage
  h[10] = fault_entry;                                       // SVCall (never used)
  h[11] = fault_entry;                                       // DebugMonitor
  h[13] = fault_entry;                                       // PendSV (never used)
  h[14] = systick_irq;
  for (uint32_t i = 0; i < ahrs::stm32::irq::kCount; ++i) h[kCoreVectors - 1 + i] = unexpected_irq;
  h[kCoreVectors - 1 + ahrs::stm32::irq::kUsart1] = usart1_irq;
  return t;
}

}  // namespace

// At 0x08000000, which the STM32 maps at 0 when it boots from flash (VTOR resets to 0).
[[gnu::used, gnu::section(".isr_vector")]] constinit const VectorTable g_vectors = make_table();
