// InvenSense MPU-6000 accelerometer and gyro on SPI (product specification PS-MPU-6000A-00 and
// register map RM-MPU-6000A-00, rev 4.2), configured for the calibration: ±4 g (8192 LSB/g),
// ±500 °/s (65.5 LSB per °/s), digital low-pass 94/98 Hz, sample rate 1 kHz / (1 + 9) = 100 Hz,
// data-ready interrupt flag enabled, the I²C interface disabled (SPI only), clock from the X
// gyro's PLL.
//   init(): WHO_AM_I (0x75) must read 0x68; PWR_MGMT_1.DEVICE_RESET, 100 ms, SIGNAL_PATH_RESET of
//   gyro, accelerometer and temperature, 100 ms (the SPI reset sequence of the register map,
//   section 4.28); the configuration written and read back.
//   read(): one burst from INT_STATUS (0x3A) through GYRO_ZOUT_L (0x48); reading INT_STATUS
//   clears DATA_RDY_INT. Without it the previous reading is kept (counted as stale). Outputs are
//   big-endian; a component at the 16-bit limits is counted as saturated. Temperature in °C is
//   TEMP_OUT / 340 + 36.53.
#pragma once
#include <cstdint>

#include "lis3mdl.hpp"  // SensorCounters
#include "sensor_bus.hpp"

namespace ahrs::stm32 {

namespace mpu6000 {
inline constexpr uint8_t kSmplrtDiv = 0x19;
inline constexpr uint8_t kConfig = 0x1A;
inline constexpr uint8_t kGyroConfig = 0x1B;
inline constexpr uint8_t kAccelConfig = 0x1C;
inline constexpr uint8_t kIntEnable = 0x38;
inline constexpr uint8_t kIntStatus = 0x3A;
inline constexpr uint8_t kAccelXoutH = 0x3B;
inline constexpr uint8_t kSignalPathReset = 0x68;
inline constexpr uint8_t kUserCtrl = 0x6A;
inline constexpr uint8_t kPwrMgmt1 = 0x6B;
inline constexpr uint8_t kWhoAmI = 0x75;
inline constexpr uint8_t kWhoAmIValue = 0x68;
inline constexpr uint8_t kPwrDeviceReset = 0x80;
inline constexpr uint8_t kPwrClkPllX = 0x01;
inline constexpr uint8_t kSignalPathAll = 0x07;
inline constexpr uint8_t kUserI2cIfDis = 0x10;
inline constexpr uint8_t kIntDataRdy = 0x01;
// Register, value: written in this order after the reset, then read back.
struct Setting {
  uint8_t reg, value;
};
inline constexpr Setting kSettings[] = {
    {kPwrMgmt1, kPwrClkPllX}, {kUserCtrl, kUserI2cIfDis}, {kSmplrtDiv, 9},
    {kConfig, 0x02},          {kGyroConfig, 0x08},        {kAccelConfig, 0x08},
    {kIntEnable, kIntDataRdy}};
inline constexpr float kGPerCount = 1.0f / 8192.0f;
inline constexpr float kDpsPerCount = 1.0f / 65.5f;
inline constexpr float kFullScaleG = 4.0f;
inline constexpr float kFullScaleDps = 500.0f;
}  // namespace mpu6000

class Mpu6000 {
 public:
  explicit Mpu6000(RegisterBus& bus) : bus_(bus) {}

  SensorFault init();
  // The latest reading in chip axes, counts, and the temperature in °C × 100.
  bool read(int16_t (&acc)[3], int16_t (&gyro)[3], int16_t& temperature_centi);

  SensorFault fault() const { return fault_; }
  uint8_t who_am_i() const { return who_am_i_; }
  const SensorCounters& counters() const { return counters_; }

 private:
  SensorFault fail(BusStatus s);

  RegisterBus& bus_;
  SensorFault fault_ = SensorFault::absent;
  uint8_t who_am_i_ = 0;
  int16_t acc_[3] = {0, 0, 0};
  int16_t gyro_[3] = {0, 0, 0};
  int16_t temp_centi_ = 0;
  SensorCounters counters_{};
};

}  // namespace ahrs::stm32
