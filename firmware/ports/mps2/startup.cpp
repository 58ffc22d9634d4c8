// The vector table of the image, and the port's hooks of the shared start-up code
// (firmware/ports/common: reset handler, fault reports): console lines and exit through
// semihosting, so run-qemu shows them and QEMU ends with the image's status.
#include <cstdint>

#include "port_hooks.hpp"
#include "regs.hpp"
#include "semihost.hpp"

// Symbols of mps2.ld and of common/startup.cpp.
extern "C" {
extern uint32_t __stack_end__[];
void Reset_Handler();
void fault_entry();
void unexpected_irq();
void uart0_rx_irq();
void uart0_tx_irq();
void uart_overrun_irq();
void timer0_irq();
void timer1_irq();
}

namespace {

using Handler = void (*)();

constexpr uint32_t kCoreVectors = 16;

// The initial stack pointer as a data pointer (an implicit conversion, so the table is a constant
// the linker fills in, never code run at start-up), then the handlers.
struct VectorTable {
  const void* initial_sp;
  Handler handlers[kCoreVectors - 1 + ahrs::mps2::irq::kCount];
};

}  // namespace

// The Cortex-M vector table at address 0 (VTOR resets to 0): initial stack pointer, reset, the
// system exceptions and the 32 interrupt lines of the AN386.
[[gnu::used, gnu::section(".isr_vector")]] const VectorTable g_vectors = {
    __stack_end__,
    {Reset_Handler,
    fault_entry,  // NMI
    fault_entry,  // HardFault
    fault_entry,  // MemManage
    fault_entry,  // BusFault
    fault_entry,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    fault_entry,  // SVCall (never used)
    fault_entry,  // DebugMonitor
    nullptr,
    fault_entry,  // PendSV (never used)
    unexpected_irq,  // SysTick (never enabled)
    // IRQ 0..31
    uart0_rx_irq, uart0_tx_irq, unexpected_irq, unexpected_irq,        //  0..3
    unexpected_irq, unexpected_irq, unexpected_irq, unexpected_irq,    //  4..7
    timer0_irq, timer1_irq, unexpected_irq, unexpected_irq,            //  8..11
    uart_overrun_irq, unexpected_irq, unexpected_irq, unexpected_irq,  // 12..15
    unexpected_irq, unexpected_irq, unexpected_irq, unexpected_irq,    // 16..19
    unexpected_irq, unexpected_irq, unexpected_irq, unexpected_irq,    // 20..23
    unexpected_irq, unexpected_irq, unexpected_irq, unexpected_irq,    // 24..27
    unexpected_irq, unexpected_irq, unexpected_irq, unexpected_irq},   // 28..31
};

namespace ahrs::port {

const char kConsolePrefix[] = "ahrs-mps2: ";
void console_write(const char* line) { semihost::print(line); }
void halt(bool success) { semihost::exit(success); }

}  // namespace ahrs::port
