// ST LIS3MDL three-axis magnetometer on I²C (datasheet DocID024204, rev 6), configured for the
// calibration: ±4 gauss (6842 LSB/gauss: 0.01462 µT per count, ±400 µT), X/Y and Z in
// ultra-high-performance mode with FAST_ODR (155 Hz, above the App's 100 Hz sampling), continuous
// conversion, block data update (the high and low bytes of a reading belong together),
// little-endian output.
//   init(): WHO_AM_I (0x0F) must read 0x3D; soft reset (CTRL_REG2.SOFT_RST), then CTRL_REG1-5
//   written and read back.
//   read(): one burst from STATUS_REG (0x27) through OUT_Z_H (0x2D). STATUS.ZYXDA says a new
//   reading is there; reading the outputs clears it. Without it the previous reading is kept
//   (counted as stale); STATUS.ZYXOR (a reading overwritten unread) is counted as an overrun;
//   a component at the 16-bit limits is counted as saturated.
#pragma once
#include <cstdint>

#include "sensor_bus.hpp"

namespace ahrs::stm32 {

namespace lis3mdl {
inline constexpr uint8_t kI2cAddress = 0x1C;  // SA1 low (0x1E with SA1 high)
inline constexpr uint8_t kWhoAmI = 0x0F;
inline constexpr uint8_t kWhoAmIValue = 0x3D;
inline constexpr uint8_t kCtrlReg1 = 0x20;
inline constexpr uint8_t kCtrlReg2 = 0x21;
inline constexpr uint8_t kCtrlReg3 = 0x22;
inline constexpr uint8_t kCtrlReg4 = 0x23;
inline constexpr uint8_t kCtrlReg5 = 0x24;
inline constexpr uint8_t kStatusReg = 0x27;
inline constexpr uint8_t kOutXL = 0x28;
inline constexpr uint8_t kAutoIncrement = 0x80;  // I²C: MSB of the sub-address
inline constexpr uint8_t kCtrl2SoftRst = 0x04;
inline constexpr uint8_t kStatusZyxda = 0x08;
inline constexpr uint8_t kStatusZyxor = 0x80;
// CTRL_REG1: TEMP_EN 0, OM = 11 (ultra-high performance), FAST_ODR; CTRL_REG2: FS = ±4 gauss;
// CTRL_REG3: MD = 00 (continuous); CTRL_REG4: OMZ = 11, BLE = 0; CTRL_REG5: BDU.
inline constexpr uint8_t kConfig[5] = {0x62, 0x00, 0x00, 0x0C, 0x40};
inline constexpr float kMicroteslaPerCount = 100.0f / 6842.0f;
inline constexpr float kFullScaleMicrotesla = 400.0f;
}  // namespace lis3mdl

struct SensorCounters {
  uint32_t readings = 0;
  uint32_t stale = 0;      // no new data since the last read
  uint32_t overruns = 0;   // the chip overwrote a reading not read
  uint32_t saturated = 0;  // readings with a component at the 16-bit limit
  uint32_t bus_errors = 0;
};

class Lis3mdl {
 public:
  explicit Lis3mdl(RegisterBus& bus) : bus_(bus) {}

  SensorFault init();
  // The latest reading in chip axes, counts. False on a bus error (the fault is then bus_stuck
  // or absent) or before init() succeeded.
  bool read(int16_t (&mag)[3]);

  SensorFault fault() const { return fault_; }
  uint8_t who_am_i() const { return who_am_i_; }
  const SensorCounters& counters() const { return counters_; }

 private:
  RegisterBus& bus_;
  SensorFault fault_ = SensorFault::absent;
  uint8_t who_am_i_ = 0;
  int16_t last_[3] = {0, 0, 0};
  SensorCounters counters_{};
};

}  // namespace ahrs::stm32
