// The small bus interface the sensor drivers talk through: register reads and writes to one chip
// (an I²C address or an SPI chip select, fixed by the implementation), and a delay. On the board
// the STM32's I²C and SPI peripherals implement it (i2c_bus.hpp, spi_bus.hpp), with every wait
// bounded; on the host, register-level models of the chips (tests/stm32f405).
#pragma once
#include <cstdint>

namespace ahrs::stm32 {

enum class BusStatus : uint8_t {
  ok,
  nack,     // I²C: no chip acknowledged its address (absent, or wrong address)
  timeout,  // a flag never came: the bus is stuck (SDA held low, no clock, peripheral fault)
};

class RegisterBus {
 public:
  // Reads n bytes from consecutive registers starting at reg (the driver sets the chip's own
  // auto-increment bit in reg where it needs one; an SPI bus adds the read bit itself).
  virtual BusStatus read(uint8_t reg, uint8_t* buf, uint32_t n) = 0;
  virtual BusStatus write(uint8_t reg, uint8_t value) = 0;
  virtual void delay_ms(uint32_t ms) = 0;

 protected:
  ~RegisterBus() = default;
};

// Why a sensor is not delivering, for `info` (sensor model) and the console.
enum class SensorFault : uint8_t {
  none,
  absent,         // no answer (I²C NACK; SPI reads all 0x00 or all 0xFF)
  wrong_id,       // WHO_AM_I answered, but not what the chip must answer
  bus_stuck,      // a bus timeout
  config_failed,  // a configuration register did not read back as written
};

// "absent", "wrong id", "bus stuck", "config failed" ("ok" for none).
const char* sensor_fault_text(SensorFault f);

}  // namespace ahrs::stm32
