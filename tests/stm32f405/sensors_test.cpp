// The STM32F405 port's sensor drivers (LIS3MDL magnetometer, MPU-6000 IMU, and the board's
// Sensors built on them) against register-level models of the chips (chip_models.hpp): they
// identify, reset and configure the chip, decode its data with the right byte order and
// scales, follow its data-ready and overrun flags, count saturation, and turn an absent chip,
// a wrong WHO_AM_I and a stuck bus into a named fault in `info` with no reading, never a hang.
#include <gtest/gtest.h>

#include <string>

#include "board_sensors.hpp"
#include "chip_models.hpp"

namespace stm32_test {
namespace {

using ahrs::stm32::BoardSensors;
using ahrs::stm32::Lis3mdl;
using ahrs::stm32::Mpu6000;
using ahrs::stm32::SensorFault;

TEST(Stm32Lis3mdl, IdentifiesResetsAndConfigures) {
  Lis3mdlModel chip;
  chip.regs[0x21] = 0x60;  // left at ±16 gauss by an earlier program: the soft reset clears it
  Lis3mdl mag(chip);
  ASSERT_EQ(mag.init(), SensorFault::none);
  EXPECT_EQ(chip.soft_resets, 1u);
  EXPECT_EQ(chip.regs[0x20], 0x62) << "ultra-high performance X/Y, FAST_ODR";
  EXPECT_EQ(chip.regs[0x21], 0x00) << "±4 gauss";
  EXPECT_EQ(chip.regs[0x22], 0x00) << "continuous conversion";
  EXPECT_EQ(chip.regs[0x23], 0x0C) << "ultra-high performance Z, little-endian";
  EXPECT_EQ(chip.regs[0x24], 0x40) << "block data update";
}

TEST(Stm32Lis3mdl, ReadsLittleEndianAndFollowsTheStatusFlags) {
  Lis3mdlModel chip;
  Lis3mdl mag(chip);
  ASSERT_EQ(mag.init(), SensorFault::none);
  int16_t m[3];
  chip.convert(1234, -2, -30000);
  ASSERT_TRUE(mag.read(m));
  EXPECT_EQ(m[0], 1234);
  EXPECT_EQ(m[1], -2);
  EXPECT_EQ(m[2], -30000);
  EXPECT_EQ(mag.counters().stale, 0u);
  // No conversion since: the same reading again, counted stale.
  ASSERT_TRUE(mag.read(m));
  EXPECT_EQ(m[0], 1234);
  EXPECT_EQ(mag.counters().stale, 1u);
  // Two conversions without a read between: an overrun, and the newer value.
  chip.convert(1, 2, 3);
  chip.convert(4, 5, 6);
  ASSERT_TRUE(mag.read(m));
  EXPECT_EQ(m[0], 4);
  EXPECT_EQ(mag.counters().overruns, 1u);
  chip.convert(INT16_MAX, 0, 0);
  ASSERT_TRUE(mag.read(m));
  EXPECT_EQ(mag.counters().saturated, 1u);
  EXPECT_EQ(mag.counters().readings, 4u);
}

TEST(Stm32Lis3mdl, AbsentWrongAndStuckAreFaultsWithoutReadings) {
  int16_t m[3];
  {
    Lis3mdlModel chip;
    chip.mode = ChipMode::absent;
    Lis3mdl mag(chip);
    EXPECT_EQ(mag.init(), SensorFault::absent);
    EXPECT_FALSE(mag.read(m));
  }
  {
    Lis3mdlModel chip;
    chip.who_am_i = 0x3C;
    Lis3mdl mag(chip);
    EXPECT_EQ(mag.init(), SensorFault::wrong_id);
    EXPECT_EQ(mag.who_am_i(), 0x3C);
    EXPECT_EQ(chip.writes, 0u) << "nothing is written to a chip that is not a LIS3MDL";
    EXPECT_FALSE(mag.read(m));
  }
  {
    Lis3mdlModel chip;
    chip.mode = ChipMode::stuck_bus;
    Lis3mdl mag(chip);
    EXPECT_EQ(mag.init(), SensorFault::bus_stuck);
    EXPECT_FALSE(mag.read(m));
  }
  {
    // Working, then the bus sticks: the next read fails and the fault is kept.
    Lis3mdlModel chip;
    Lis3mdl mag(chip);
    ASSERT_EQ(mag.init(), SensorFault::none);
    chip.mode = ChipMode::stuck_bus;
    EXPECT_FALSE(mag.read(m));
    EXPECT_EQ(mag.fault(), SensorFault::bus_stuck);
    EXPECT_EQ(mag.counters().bus_errors, 1u);
  }
}

TEST(Stm32Mpu6000, ResetsWakesAndConfigures) {
  Mpu6000Model chip;
  Mpu6000 imu(chip);
  ASSERT_EQ(imu.init(), SensorFault::none);
  EXPECT_EQ(chip.device_resets, 1u);
  EXPECT_EQ(chip.signal_path_resets, 1u);
  EXPECT_GE(chip.delayed_ms, 200u) << "100 ms after each reset";
  EXPECT_EQ(chip.regs[0x6B], 0x01) << "awake, PLL on the X gyro";
  EXPECT_EQ(chip.regs[0x6A], 0x10) << "I2C interface disabled";
  EXPECT_EQ(chip.regs[0x19], 9) << "100 Hz";
  EXPECT_EQ(chip.regs[0x1B], 0x08) << "±500 °/s";
  EXPECT_EQ(chip.regs[0x1C], 0x08) << "±4 g";
  EXPECT_EQ(chip.regs[0x38], 0x01) << "data-ready flag enabled";
}

TEST(Stm32Mpu6000, ReadsBigEndianTemperatureAndDataReady) {
  Mpu6000Model chip;
  Mpu6000 imu(chip);
  ASSERT_EQ(imu.init(), SensorFault::none);
  int16_t a[3], g[3], t;
  chip.sample({8192, -8192, 300}, 340, {655, -1, INT16_MIN});
  ASSERT_TRUE(imu.read(a, g, t));
  EXPECT_EQ(a[0], 8192);
  EXPECT_EQ(a[1], -8192);
  EXPECT_EQ(a[2], 300);
  EXPECT_EQ(g[0], 655);
  EXPECT_EQ(g[1], -1);
  EXPECT_EQ(t, 3753) << "340 / 340 + 36.53 °C";
  EXPECT_EQ(imu.counters().saturated, 1u);
  EXPECT_EQ(chip.regs[0x3A], 0) << "reading INT_STATUS cleared DATA_RDY_INT";
  ASSERT_TRUE(imu.read(a, g, t));
  EXPECT_EQ(imu.counters().stale, 1u);
  chip.sample({0, 0, 0}, -3400, {0, 0, 0});
  ASSERT_TRUE(imu.read(a, g, t));
  EXPECT_EQ(t, 2653) << "-3400 / 340 + 36.53 °C";
}

TEST(Stm32Mpu6000, AbsentWrongAndStuckAreFaultsWithoutReadings) {
  int16_t a[3], g[3], t;
  {
    Mpu6000Model chip;
    chip.mode = ChipMode::absent;
    Mpu6000 imu(chip);
    EXPECT_EQ(imu.init(), SensorFault::absent);
    EXPECT_FALSE(imu.read(a, g, t));
  }
  {
    Mpu6000Model chip;
    chip.who_am_i = 0x70;  // an MPU-6500
    Mpu6000 imu(chip);
    EXPECT_EQ(imu.init(), SensorFault::wrong_id);
    EXPECT_EQ(chip.writes, 0u);
    EXPECT_FALSE(imu.read(a, g, t));
  }
  {
    Mpu6000Model chip;
    chip.mode = ChipMode::stuck_bus;
    Mpu6000 imu(chip);
    EXPECT_EQ(imu.init(), SensorFault::bus_stuck);
    EXPECT_FALSE(imu.read(a, g, t));
  }
}

std::string model_of(Lis3mdlModel& mag, Mpu6000Model& imu, bool* ok = nullptr) {
  BoardSensors s(mag, imu);
  const bool good = s.init();
  if (ok != nullptr) *ok = good;
  ahrs::app::SensorReading r{};
  EXPECT_EQ(s.read(0, r), good) << "a reading exactly when both chips work";
  return s.info().model;
}

TEST(Stm32BoardSensors, InfoNamesTheChipsOrTheFault) {
  {
    Lis3mdlModel mag;
    Mpu6000Model imu;
    bool ok = false;
    EXPECT_EQ(model_of(mag, imu, &ok), "lis3mdl+mpu6000");
    EXPECT_TRUE(ok);
    BoardSensors s(mag, imu);
    ASSERT_TRUE(s.init());
    const ahrs::app::SensorInfo i = s.info();
    EXPECT_FLOAT_EQ(i.mag_scale, 100.0f / 6842.0f);
    EXPECT_FLOAT_EQ(i.acc_scale, 1.0f / 8192.0f);
    EXPECT_FLOAT_EQ(i.gyro_scale, 1.0f / 65.5f);
    EXPECT_EQ(i.mag_full_scale, 400.0f);
    EXPECT_EQ(i.acc_full_scale, 4.0f);
    EXPECT_EQ(i.gyro_full_scale, 500.0f);
  }
  {
    Lis3mdlModel mag;
    Mpu6000Model imu;
    mag.mode = ChipMode::absent;
    EXPECT_EQ(model_of(mag, imu), "mag absent");
  }
  {
    Lis3mdlModel mag;
    Mpu6000Model imu;
    imu.who_am_i = 0x70;
    EXPECT_EQ(model_of(mag, imu), "imu wrong id 0x70");
  }
  {
    Lis3mdlModel mag;
    Mpu6000Model imu;
    mag.mode = ChipMode::stuck_bus;
    EXPECT_EQ(model_of(mag, imu), "mag bus stuck");
  }
}

}  // namespace
}  // namespace stm32_test
