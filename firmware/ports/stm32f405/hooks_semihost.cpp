// The QEMU image's hooks of the shared start-up code (port_hooks.hpp): console lines and exit
// through semihosting, so run-qemu shows them and QEMU ends with the image's status.
#include "port_hooks.hpp"
#include "semihost.hpp"

namespace ahrs::port {

const char kConsolePrefix[] = "ahrs-stm32: ";
void console_write(const char* line) { semihost::print(line); }
void halt(bool success) { semihost::exit(success); }

}  // namespace ahrs::port
