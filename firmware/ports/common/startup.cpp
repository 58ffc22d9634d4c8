// Reset and exception entry shared by the Cortex-M4F ports: the reset handler (FPU on, .data
// copied, .bss zeroed, stack painted, constructors run, main()), and fault handlers that say
// what happened on the console and stop the image (port_hooks.hpp) instead of hanging silently.
// Each port's vector table (its own startup file) points at these.
#include <cstdint>
#include <cstring>

#include "console.hpp"
#include "cortex_m.hpp"
#include "port_hooks.hpp"
#include "stack.hpp"

// Symbols of the port's linker script.
extern "C" {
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
}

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
  ahrs::port::stack_paint();
  // Constructors of namespace-scope objects (the ports keep none that need the heap; the App's
  // objects are function-local statics of main, built in order when main reaches them).
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int code = main();
  ahrs::port::halt(code == 0);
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
  using ahrs::port::reg;
  namespace scs = ahrs::port::scs;
  ahrs::port::Line()
      .text("fault: exception ")
      .dec(ipsr & 0x1FF)
      .text(" pc ")
      .hex(frame[6])
      .text(" lr ")
      .hex(frame[5])
      .text(" cfsr ")
      .hex(reg(scs::kCfsr))
      .text(" hfsr ")
      .hex(reg(scs::kHfsr))
      .text(" mmfar ")
      .hex(reg(scs::kMmfar))
      .text(" bfar ")
      .hex(reg(scs::kBfar))
      .text(" exc_return ")
      .hex(exc_return)
      .text(ahrs::port::stack_overflowed() ? " (stack overflowed)" : "")
      .emit();
  ahrs::port::halt(false);
}

void unexpected_irq() {
  uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  ahrs::port::Line().text("unexpected exception ").dec(ipsr & 0x1FF).emit();
  ahrs::port::halt(false);
}

// A call through an unset virtual function: never expected; without this the C++ runtime's
// version would pull in std::terminate and abort().
extern "C" void __cxa_pure_virtual() {
  ahrs::port::Line().text("pure virtual function called").emit();
  ahrs::port::halt(false);
}
