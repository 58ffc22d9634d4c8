#include "stack.hpp"

// Defined by the port's linker script: the stack occupies [__stack_start__, __stack_end__).
extern "C" uint32_t __stack_start__[];
extern "C" uint32_t __stack_end__[];

namespace ahrs::port {

// Runs with the stack in use, so it stops a little below its own frame; everything above that
// has been written by reset already and counts as used anyway. Not inlined, so that its frame
// is the one the margin refers to.
[[gnu::noinline]] void stack_paint() {
  uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  volatile uint32_t* p = __stack_start__;
  uint32_t* const stop = sp - 16;  // 64 bytes below the current frame
  while (p < stop) *p++ = kStackPaint;
}

uint32_t stack_high_water() {
  const volatile uint32_t* p = __stack_start__;
  while (p < __stack_end__ && *p == kStackPaint) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(__stack_end__) -
                               reinterpret_cast<uintptr_t>(p));
}

uint32_t stack_size() {
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(__stack_end__) -
                               reinterpret_cast<uintptr_t>(__stack_start__));
}

bool stack_overflowed() {
  return *static_cast<const volatile uint32_t*>(__stack_start__) != kStackPaint;
}

}  // namespace ahrs::port
