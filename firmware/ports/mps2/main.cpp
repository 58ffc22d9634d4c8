// The firmware application (firmware/app, unchanged) on QEMU's mps2-an386 Cortex-M4F board.
// main() builds the hardware objects of hal.hpp as statics and hands them to the App by
// reference: UART0 (uart.hpp), the 64-bit clock from timer 0 (clock.hpp), the non-volatile
// memory in a host file (nv_semihost.hpp) and, since QEMU has no magnetometer, the emulator's
// sensor physics (firmware/physics) compiled into the image as the sensor and the turntable.
// Then it calls App::poll() for ever: again at once while calibration work is pending (the GA
// is never slowed by sleeping, and its device time is its instruction count), otherwise it
// sleeps in WFI until the next interrupt (a byte, the 1 ms tick).
#include <cstdint>

#include "ahrs/app/app.hpp"
#include "ahrs/physics/board.hpp"
#include "ahrs/physics/config.hpp"
#include "boot_args.hpp"
#include "clock.hpp"
#include "console.hpp"
#include "nv_semihost.hpp"
#include "regs.hpp"
#include "semihost.hpp"
#include "stack_watch.hpp"
#include "uart.hpp"

namespace {

using namespace ahrs;
using port::Line;

constexpr uint32_t kBaud = 115200;
constexpr uint32_t kCommandLineMax = 512;

[[noreturn]] void fail(const char* what, const char* detail) {
  Line().text(what).text(detail).emit();
  port::halt(false);
}

// Sleeps until an interrupt is pending. Interrupts are masked around the check so that a byte
// arriving between the check and WFI still ends the WFI (a pending interrupt wakes it even
// while masked); it is then handled as soon as the mask is lifted.
// It does not sleep while transmit bytes wait for the host either. Under QEMU's -icount
// sleep=off, time asleep costs nothing, so an idle board runs through device time far faster
// than real time (about 100x); if the host stops reading (a loaded machine), a board that went
// on sleeping would fill the pty within a fraction of a second and drop stream frames. Awake,
// device time advances only by the instructions executed, close to real time, which gives the
// host seconds instead. On a real board this only means no sleep while the UART is busy.
void idle(const mps2::Mps2Uart& uart) {
  const uint32_t primask = mps2::irq_save();
  if (!uart.rx_pending() && !uart.tx_pending()) asm volatile("dsb\n wfi" ::: "memory");
  mps2::irq_restore(primask);
}

}  // namespace

int main() {
  static char command_line[kCommandLineMax];
  static port::BootArgs args;
  static char error[128];
  if (!port::semihost::command_line(command_line, sizeof command_line)) command_line[0] = '\0';
  if (!port::parse_boot_args(command_line, args, error, sizeof error)) fail(error, "");

  static port::SemihostNv nv;
  if (args.nv[0] != '\0') {
    switch (nv.open(args.nv)) {
      case port::SemihostNv::OpenResult::ok:
        break;
      case port::SemihostNv::OpenResult::cannot_open:
        fail("nv: cannot open ", args.nv);
      case port::SemihostNv::OpenResult::wrong_size:
        fail("nv: not a 4096-byte file: ", args.nv);
    }
  }

  static physics::PhysicsConfig config;
  const physics::ConfigError e = physics::physics_preset(args.preset, physics::EarthField{}, config);
  if (e != physics::ConfigError::ok) fail("preset: ", physics::config_error_text(e));
  config.manoeuvre.envelope_deg = static_cast<float>(args.envelope_deg);  // 1..180: valid

  static mps2::Mps2Clock clock;
  static mps2::Mps2Uart uart;
  static physics::SimulatedBoard board(config, args.seed);
  clock.start();
  uart.start(kBaud);
  asm volatile("cpsie i" ::: "memory");

  Line().text("boot: preset ").text(args.preset).text(", seed ").dec(args.seed)
      .text(", envelope ").dec(args.envelope_deg)
      .text(", serial ").text(args.serial).text(", nv ")
      .text(args.nv[0] != '\0' ? args.nv : "(none)").emit();

  static app::App firmware(board, clock, uart, nv, &board, args.serial, args.boot_id);
  firmware.boot();

  port::StackWatch stack;
  for (;;) {
    if (firmware.poll()) continue;
    stack.check(clock.now_us());
    idle(uart);
  }
}
