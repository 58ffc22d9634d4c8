// Register-level host models of the two sensor chips, written from their datasheets, as the
// drivers' RegisterBus (firmware/ports/stm32f405/sensor_bus.hpp):
//  - LIS3MDL (DocID024204): 64 registers with their reset values (WHO_AM_I 0x3D, CTRL_REG1 0x10,
//    CTRL_REG3 0x03: power-down); a multi-byte I²C read auto-increments only with the
//    sub-address MSB set; CTRL_REG2.SOFT_RST restores the reset values; a conversion (convert())
//    happens only in continuous mode, sets STATUS.ZYXDA and, if the previous one was not read,
//    STATUS.ZYXOR; reading the outputs clears both; BLE selects the byte order;
//  - MPU-6000 (RM-MPU-6000A-00): 128 registers (PWR_MGMT_1 0x40: asleep, WHO_AM_I 0x68); burst
//    reads auto-increment; PWR_MGMT_1.DEVICE_RESET restores the reset values; a sample
//    (sample()) lands only when awake, big-endian, and sets INT_STATUS.DATA_RDY_INT if enabled;
//    reading INT_STATUS clears it.
// Each can be absent (I²C: NACK; SPI: MISO pulled up, every byte 0xFF), answer with another
// WHO_AM_I, or sit on a stuck bus (every transfer times out).
#pragma once
#include <cstdint>
#include <vector>

#include "lis3mdl.hpp"
#include "mpu6000.hpp"
#include "sensor_bus.hpp"

namespace stm32_test {

using ahrs::stm32::BusStatus;

enum class ChipMode { present, absent, stuck_bus };

class ChipModel : public ahrs::stm32::RegisterBus {
 public:
  ChipMode mode = ChipMode::present;
  uint32_t delayed_ms = 0;
  uint32_t writes = 0;

  void delay_ms(uint32_t ms) override { delayed_ms += ms; }

 protected:
  ~ChipModel() = default;
};

class Lis3mdlModel final : public ChipModel {
 public:
  Lis3mdlModel() { reset(); }
  uint8_t who_am_i = 0x3D;
  uint8_t regs[64] = {};
  uint32_t soft_resets = 0;

  void reset() {
    for (auto& r : regs) r = 0;
    regs[0x0F] = who_am_i;
    regs[0x20] = 0x10;
    regs[0x22] = 0x03;
  }

  void convert(int16_t x, int16_t y, int16_t z) {
    if ((regs[0x22] & 0x03) != 0) return;  // not continuous: no conversion
    if ((regs[0x27] & 0x08) != 0) regs[0x27] |= 0x80;  // ZYXOR
    regs[0x27] |= 0x08 | 0x07;
    const bool big = (regs[0x23] & 0x02) != 0;
    const int16_t v[3] = {x, y, z};
    for (int i = 0; i < 3; ++i) {
      const auto u = static_cast<uint16_t>(v[i]);
      regs[0x28 + 2 * i] = static_cast<uint8_t>(big ? u >> 8 : u & 0xFF);
      regs[0x29 + 2 * i] = static_cast<uint8_t>(big ? u & 0xFF : u >> 8);
    }
  }

  BusStatus read(uint8_t reg, uint8_t* buf, uint32_t n) override {
    if (mode == ChipMode::absent) return BusStatus::nack;
    if (mode == ChipMode::stuck_bus) return BusStatus::timeout;
    regs[0x0F] = who_am_i;
    const bool inc = (reg & 0x80) != 0;
    uint8_t at = reg & 0x3F;
    bool outputs = false;
    for (uint32_t i = 0; i < n; ++i) {
      buf[i] = regs[at];
      outputs = outputs || (at >= 0x28 && at <= 0x2D);
      if (inc) at = (at + 1) & 0x3F;
    }
    if (outputs) regs[0x27] = 0;  // the read clears ZYXDA and ZYXOR
    return BusStatus::ok;
  }

  BusStatus write(uint8_t reg, uint8_t value) override {
    if (mode == ChipMode::absent) return BusStatus::nack;
    if (mode == ChipMode::stuck_bus) return BusStatus::timeout;
    ++writes;
    const uint8_t at = reg & 0x3F;
    if (at == 0x21 && (value & 0x04) != 0) {
      ++soft_resets;
      reset();
      return BusStatus::ok;
    }
    if (at >= 0x20 && at <= 0x24) regs[at] = value;  // the others are read-only or unused here
    return BusStatus::ok;
  }
};

class Mpu6000Model final : public ChipModel {
 public:
  Mpu6000Model() { reset(); }
  uint8_t who_am_i = 0x68;
  uint8_t regs[128] = {};
  uint32_t device_resets = 0;
  uint32_t signal_path_resets = 0;

  void reset() {
    for (auto& r : regs) r = 0;
    regs[0x6B] = 0x40;
    regs[0x75] = who_am_i;
  }

  void sample(const int16_t (&acc)[3], int16_t temp_raw, const int16_t (&gyro)[3]) {
    if ((regs[0x6B] & 0x40) != 0) return;  // asleep
    const int16_t v[7] = {acc[0], acc[1], acc[2], temp_raw, gyro[0], gyro[1], gyro[2]};
    for (int i = 0; i < 7; ++i) {
      regs[0x3B + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(v[i]) >> 8);
      regs[0x3C + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(v[i]) & 0xFF);
    }
    if ((regs[0x38] & 0x01) != 0) regs[0x3A] |= 0x01;
  }

  BusStatus read(uint8_t reg, uint8_t* buf, uint32_t n) override {
    if (mode == ChipMode::stuck_bus) return BusStatus::timeout;
    if (mode == ChipMode::absent) {
      for (uint32_t i = 0; i < n; ++i) buf[i] = 0xFF;
      return BusStatus::ok;
    }
    regs[0x75] = who_am_i;
    uint8_t at = reg & 0x7F;
    bool status = false;
    for (uint32_t i = 0; i < n; ++i) {
      status = status || at == 0x3A;
      buf[i] = regs[at];
      at = (at + 1) & 0x7F;
    }
    if (status) regs[0x3A] = 0;
    return BusStatus::ok;
  }

  BusStatus write(uint8_t reg, uint8_t value) override {
    if (mode == ChipMode::stuck_bus) return BusStatus::timeout;
    if (mode == ChipMode::absent) return BusStatus::ok;  // SPI: nobody listens
    ++writes;
    const uint8_t at = reg & 0x7F;
    if (at == 0x6B && (value & 0x80) != 0) {
      ++device_resets;
      reset();
      return BusStatus::ok;
    }
    if (at == 0x68) {
      ++signal_path_resets;
      return BusStatus::ok;  // self-clearing
    }
    if (at == 0x3A || (at >= 0x3B && at <= 0x48) || at == 0x75) return BusStatus::ok;  // read-only
    regs[at] = value;
    return BusStatus::ok;
  }
};

}  // namespace stm32_test
