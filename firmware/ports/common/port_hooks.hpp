// What each Cortex-M port supplies to the shared code of firmware/ports/common: where console
// lines go, and how the image stops for good. Under QEMU both are semihosting calls; on silicon,
// where a semihosting call without a debugger is itself a fault, the port does something else.
#pragma once

namespace ahrs::port {

// The prefix of every console line, e.g. "ahrs-mps2: ".
extern const char kConsolePrefix[];

// Writes one NUL-terminated line (with its newline) to the console.
void console_write(const char* line);

// Ends the program: under QEMU the emulation exits with status 0 (success) or 1; on silicon the
// MCU resets.
[[noreturn]] void halt(bool success);

}  // namespace ahrs::port
