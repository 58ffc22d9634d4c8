// The stack's high-water mark. The reset handler fills the whole stack with a pattern before
// main() runs; the deepest word ever written is then the lowest one that lost the pattern. The
// stack sits at the bottom of RAM (linker script), below .data and .bss, so an overflow runs
// off the end of RAM instead of silently into the App's buffers, and the bottom word doubles as
// a canary.
#pragma once
#include <cstdint>

namespace ahrs::port {

inline constexpr uint32_t kStackPaint = 0x5AC3A55Cu;

// Fills the stack below the caller's frame with the pattern (called once, from reset).
void stack_paint();

// Bytes of stack the program has used at most so far, out of stack_size().
uint32_t stack_high_water();
uint32_t stack_size();
// True once the bottom word was overwritten: the stack overflowed (or came within 4 bytes).
bool stack_overflowed();

}  // namespace ahrs::port
