// Reset and exception entry of the image: the vector table, the reset handler (FPU on, .data
// copied, .bss zeroed, stack painted, constructors run, main()), and fault handlers that say
// what happened on the console and end QEMU with a failure, instead of hanging silently.
#include <cstdint>
#include <cstring>

#include "console.hpp"
#include "regs.hpp"
#include "semihost.hpp"
#include "stack.hpp"

// Symbols of mps2.ld.
extern "C" {
extern uint32_t __stack_end__[];
extern uint32_t __data_start__[];
extern uint32_t __data_end__[];
extern const uint32_t __data_load__[];
extern uint32_t __bss_start__[];
extern uint32_t __bss_end__[];
extern void (*const __init_array_start[])();
extern void (*const __init_array_end[])();

int main();
void Reset_Handler();
void reset_continue();
void fault_entry();
void fault_report(const uint32_t* frame, uint32_t exc_return);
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

// The FPU (coprocessors 10 and 11) must be enabled before the first floating-point instruction,
// and a compiled function may use one anywhere (even to copy memory), so this part is assembly.
[[gnu::naked]] void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88\n"  // CPACR
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"  // CP10, CP11: full access
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b reset_continue\n"
      ".ltorg\n");
}

void reset_continue() {
  const size_t data_bytes = reinterpret_cast<uintptr_t>(__data_end__) -
                            reinterpret_cast<uintptr_t>(__data_start__);
  std::memcpy(__data_start__, __data_load__, data_bytes);
  const size_t bss_bytes = reinterpret_cast<uintptr_t>(__bss_end__) -
                           reinterpret_cast<uintptr_t>(__bss_start__);
  std::memset(__bss_start__, 0, bss_bytes);
  ahrs::mps2::stack_paint();
  // Constructors of namespace-scope objects (the port keeps none that need the heap; the App's
  // objects are function-local statics of main, built in order when main reaches them).
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int code = main();
  ahrs::mps2::semihost::exit(code == 0);
}

[[gnu::naked]] void fault_entry() {
  asm volatile(
      "tst lr, #4\n"  // EXC_RETURN bit 2: which stack holds the exception frame
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "mov r1, lr\n"
      "b fault_report\n");
}

void fault_report(const uint32_t* frame, uint32_t exc_return) {
  uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  using ahrs::mps2::reg;
  ahrs::mps2::Line()
      .text("fault: exception ")
      .dec(ipsr & 0x1FF)
      .text(" pc ")
      .hex(frame[6])
      .text(" lr ")
      .hex(frame[5])
      .text(" cfsr ")
      .hex(reg(0xE000ED28))
      .text(" hfsr ")
      .hex(reg(0xE000ED2C))
      .text(" mmfar ")
      .hex(reg(0xE000ED34))
      .text(" bfar ")
      .hex(reg(0xE000ED38))
      .text(" exc_return ")
      .hex(exc_return)
      .text(ahrs::mps2::stack_overflowed() ? " (stack overflowed)" : "")
      .emit();
  ahrs::mps2::semihost::exit(false);
}

void unexpected_irq() {
  uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  ahrs::mps2::Line().text("unexpected exception ").dec(ipsr & 0x1FF).emit();
  ahrs::mps2::semihost::exit(false);
}

// A call through an unset virtual function: never expected; without this the C++ runtime's
// version would pull in std::terminate and abort().
extern "C" void __cxa_pure_virtual() {
  ahrs::mps2::Line().text("pure virtual function called").emit();
  ahrs::mps2::semihost::exit(false);
}
