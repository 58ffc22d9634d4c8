// The board's sensors as the App's Sensors: the LIS3MDL magnetometer and the MPU-6000 IMU,
// initialised once at boot. `info` carries their state in the sensor model, e.g.
// "lis3mdl+mpu6000" when both answer, or "mag absent", "imu wrong id 0x70", "mag bus stuck" —
// and then no reading is delivered, so the host sees a board that identifies but does not
// stream, with the reason. Axes are the chips' own (the board's mounting is not known here).
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "lis3mdl.hpp"
#include "mpu6000.hpp"

namespace ahrs::stm32 {

class BoardSensors final : public ahrs::app::Sensors {
 public:
  BoardSensors(RegisterBus& mag_bus, RegisterBus& imu_bus) : mag_(mag_bus), imu_(imu_bus) {}

  // Identifies and configures both chips; true when both work.
  bool init();

  ahrs::app::SensorInfo info() const override;
  bool read(uint64_t now_us, ahrs::app::SensorReading& out) override;

  const Lis3mdl& mag() const { return mag_; }
  const Mpu6000& imu() const { return imu_; }

 private:
  Lis3mdl mag_;
  Mpu6000 imu_;
};

}  // namespace ahrs::stm32
