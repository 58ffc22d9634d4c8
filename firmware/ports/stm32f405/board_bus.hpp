// The STM32F405's I²C1 and SPI1 as RegisterBus (sensor_bus.hpp) for the sensor drivers, polled,
// every wait bounded (kBusPolls) so that a missing pull-up, a chip holding SDA low or a dead
// peripheral is a timeout, never a hang:
//  - I²C1 on PB6 (SCL) / PB7 (SDA), AF4, open drain, 100 kHz standard mode [RM0090 27.3]; a
//    register read is START, address+W, register, repeated START, address+R, the bytes (ACK
//    cleared and STOP set before the last one is read), as 27.3.3 describes; an address NACK
//    (SR1.AF) is BusStatus::nack; after a timeout or bus error the peripheral is reset;
//  - SPI1 on PA5 (SCK) / PA6 (MISO) / PA7 (MOSI), AF5, chip select PA4 (GPIO, active low),
//    mode 3, APB2 / 128 (656 kHz at 84 MHz, within the MPU-6000's 1 MHz for all registers);
//    the register address goes out with bit 7 set for a read.
// Delays count the SysTick clock.
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "sensor_bus.hpp"

namespace ahrs::stm32 {

inline constexpr uint32_t kBusPolls = 100000;

class I2c1Bus final : public RegisterBus {
 public:
  I2c1Bus(ahrs::app::Clock& clock, uint8_t address) : clock_(clock), address_(address) {}
  // Clocks and configures I²C1 for pclk1_hz (a whole number of MHz, 2..42).
  void start(uint32_t pclk1_hz);

  BusStatus read(uint8_t reg, uint8_t* buf, uint32_t n) override;
  BusStatus write(uint8_t reg, uint8_t value) override;
  void delay_ms(uint32_t ms) override;

 private:
  BusStatus begin(bool read);
  BusStatus wait(uint32_t sr1_flag);
  BusStatus fail(BusStatus s);

  ahrs::app::Clock& clock_;
  uint8_t address_;
  uint32_t pclk1_hz_ = 0;
};

class Spi1Bus final : public RegisterBus {
 public:
  explicit Spi1Bus(ahrs::app::Clock& clock) : clock_(clock) {}
  void start();

  BusStatus read(uint8_t reg, uint8_t* buf, uint32_t n) override;
  BusStatus write(uint8_t reg, uint8_t value) override;
  void delay_ms(uint32_t ms) override;

 private:
  bool transfer(uint8_t out, uint8_t& in);
  void select(bool on);

  ahrs::app::Clock& clock_;
};

}  // namespace ahrs::stm32
