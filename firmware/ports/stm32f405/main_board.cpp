// The firmware application (firmware/app, unchanged) on an STM32F405 board: the image
// scripts/flash writes. Clock tree, SysTick clock, USART1 at 921600 baud (the host link) and the
// calibration store in flash sectors 10 and 11 (flash_nv.hpp). The serial number is derived from
// the MCU's 96-bit unique ID [RM0090 39.1], so every board has its own without configuration
// (QEMU's netduinoplus2 does not map the ID: this image bus-faults there and is for silicon only;
// firmware-qemu.elf is the one for QEMU).
// Sensors: a LIS3MDL on I²C1 and an MPU-6000 on SPI1 (board_sensors.hpp); `info` names them, or
// the one that does not answer and why.
#include <cstdint>

#include "ahrs/app/app.hpp"
#include "board_bus.hpp"
#include "board_sensors.hpp"
#include "clock_tree.hpp"
#include "flash_nv.hpp"
#include "mmio_flash_bus.hpp"
#include "regs.hpp"
#include "sensor_tag.hpp"
#include "stack_watch.hpp"
#include "systick_clock.hpp"
#include "usart.hpp"

namespace {

using namespace ahrs;

constexpr uintptr_t kUniqueId = 0x1FFF7A10;  // three words

// "F405-" and 8 hex digits of a hash of the unique ID.
void serial_from_uid(char (&out)[14]) {
  uint32_t h = 2166136261u;  // FNV-1a over the 12 bytes
  for (uint32_t w = 0; w < 3; ++w) {
    const uint32_t v = stm32::reg(kUniqueId + 4 * w);
    for (uint32_t b = 0; b < 4; ++b) h = (h ^ ((v >> (8 * b)) & 0xFFu)) * 16777619u;
  }
  const char prefix[] = "F405-";
  for (uint32_t i = 0; i < 5; ++i) out[i] = prefix[i];
  for (uint32_t i = 0; i < 8; ++i) out[5 + i] = "0123456789ABCDEF"[(h >> (28 - 4 * i)) & 0xFu];
  out[13] = '\0';
}

void idle(stm32::Usart1& uart) {
  uart.flush();
  const uint32_t primask = stm32::irq_save();
  if (!uart.rx_pending() && !uart.tx_pending()) asm volatile("dsb\n wfi" ::: "memory");
  stm32::irq_restore(primask);
}

}  // namespace

int main() {
  const stm32::ClockTree tree = stm32::clock_tree_start();
  static char serial[14];
  serial_from_uid(serial);

  static stm32::MmioFlashBus flash_bus;
  static stm32::FlashNv nv(flash_bus);
  static stm32::SysTickClock clock;
  static stm32::Usart1 uart;
  clock.start(tree.sysclk_hz);
  uart.start(tree.pclk2_hz, stm32::kUsartBaud);
  asm volatile("cpsie i" ::: "memory");  // the delays of the sensors' resets count SysTick

  static stm32::I2c1Bus mag_bus(clock, stm32::lis3mdl::kI2cAddress);
  static stm32::Spi1Bus imu_bus(clock);
  mag_bus.start(tree.pclk1_hz);
  imu_bus.start();
  static stm32::BoardSensors board(mag_bus, imu_bus);
  (void)board.init();  // a failure is in info's sensor model; the App then gets no readings
  static stm32::TaggedSensors sensors(board, tree.fault == stm32::ClockFault::none ? "" : "+hsi");

  static app::App firmware(sensors, clock, uart, nv, nullptr, serial);
  firmware.boot();

  port::StackWatch stack;
  for (;;) {
    if (firmware.poll()) continue;
    stack.check(clock.now_us());
    idle(uart);
  }
}
