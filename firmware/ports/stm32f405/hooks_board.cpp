// The silicon image's hooks of the shared start-up code (port_hooks.hpp). Without a debugger a
// semihosting call is itself a fault, so console lines are kept in RAM only (the last one, for a
// debugger to read as g_last_console_line) and a stop resets the MCU: a fault on a bench board
// ends in a reboot, which the host sees as a new boot id.
#include "cortex_m.hpp"
#include "port_hooks.hpp"

extern "C" {
[[gnu::used]] char g_last_console_line[162];
}

namespace ahrs::port {

const char kConsolePrefix[] = "ahrs-stm32: ";

void console_write(const char* line) {
  uint32_t i = 0;
  for (; line[i] != '\0' && i + 1 < sizeof g_last_console_line; ++i) g_last_console_line[i] = line[i];
  g_last_console_line[i] = '\0';
}

void halt(bool) {
  asm volatile("dsb" ::: "memory");
  reg(scs::kAircr) = scs::kAircrSysReset;
  asm volatile("dsb" ::: "memory");
  for (;;) {
  }
}

}  // namespace ahrs::port
