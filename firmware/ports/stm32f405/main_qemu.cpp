// The firmware application (firmware/app, unchanged) on the STM32F405 as QEMU's netduinoplus2
// models it. The same start-up, clock tree, SysTick clock and USART1 driver as on silicon;
// what QEMU lacks is replaced as on mps2: the sensors are the emulator's physics
// (firmware/physics) compiled into the image, and the non-volatile memory is a host file reached
// through semihosting (common/nv_semihost.hpp), as are the boot arguments (common/boot_args.hpp).
//
// QEMU does not model the RCC: the clock tree's bounded waits end and the MCU "falls back" to the
// HSI, which `info` shows ("+hsi" on the sensor model), while QEMU's core and SysTick run at
// 168 MHz whatever the RCC says; so this build's time base is 168 MHz (kQemuCoreHz).
#include <cstdint>

#include "ahrs/app/app.hpp"
#include "ahrs/physics/board.hpp"
#include "ahrs/physics/config.hpp"
#include "boot_args.hpp"
#include "clock_tree.hpp"
#include "console.hpp"
#include "nv_semihost.hpp"
#include "port_hooks.hpp"
#include "regs.hpp"
#include "semihost.hpp"
#include "sensor_tag.hpp"
#include "stack_watch.hpp"
#include "systick_clock.hpp"
#include "usart.hpp"

namespace {

using namespace ahrs;
using port::Line;

constexpr uint32_t kQemuCoreHz = 168000000;
constexpr uint32_t kCommandLineMax = 512;

[[noreturn]] void fail(const char* what, const char* detail) {
  Line().text(what).text(detail).emit();
  port::halt(false);
}

// Sleeps until an interrupt is pending, unless received bytes wait or bytes wait to be sent (as
// on mps2, see its main.cpp: under -icount sleep=off an idle board must not race ahead of a host
// that is not reading). Interrupts are masked around the check, so a byte arriving in between
// still ends the WFI.
void idle(stm32::Usart1& uart) {
  uart.flush();
  const uint32_t primask = stm32::irq_save();
  if (!uart.rx_pending() && !uart.tx_pending()) asm volatile("dsb\n wfi" ::: "memory");
  stm32::irq_restore(primask);
}

}  // namespace

int main() {
  const stm32::ClockTree tree = stm32::clock_tree_start();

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

  static stm32::SysTickClock clock;
  static stm32::Usart1 uart;
  static physics::SimulatedBoard board(config, args.seed);
  static stm32::TaggedSensors sensors(board, tree.fault == stm32::ClockFault::none ? "" : "+hsi");
  clock.start(kQemuCoreHz);
  uart.start(tree.pclk2_hz, stm32::kUsartBaud);
  asm volatile("cpsie i" ::: "memory");

  Line().text("clock: ").text(stm32::clock_fault_text(tree.fault)).emit();
  Line().text("boot: preset ").text(args.preset).text(", seed ").dec(args.seed)
      .text(", envelope ").dec(args.envelope_deg)
      .text(", serial ").text(args.serial).text(", nv ")
      .text(args.nv[0] != '\0' ? args.nv : "(none)").emit();

  static app::App firmware(sensors, clock, uart, nv, &board, args.serial, args.boot_id);
  firmware.boot();

  port::StackWatch stack;
  for (;;) {
    if (firmware.poll()) continue;
    stack.check(clock.now_us());
    idle(uart);
  }
}
