#include "mpu6000.hpp"

namespace ahrs::stm32 {
namespace {

int16_t be16(const uint8_t* p) {
  return static_cast<int16_t>(static_cast<uint16_t>((p[0] << 8) | p[1]));
}

bool at_limit(int16_t v) { return v == INT16_MAX || v == INT16_MIN; }

}  // namespace

SensorFault Mpu6000::fail(BusStatus s) {
  // SPI has no acknowledge: a timeout is a peripheral that never finished a transfer.
  return fault_ = s == BusStatus::nack ? SensorFault::absent : SensorFault::bus_stuck;
}

SensorFault Mpu6000::init() {
  using namespace mpu6000;
  BusStatus s = bus_.read(kWhoAmI, &who_am_i_, 1);
  if (s != BusStatus::ok) return fail(s);
  // No chip on the select: MISO floats to a rail, so every bit reads the same.
  if (who_am_i_ == 0x00 || who_am_i_ == 0xFF) return fault_ = SensorFault::absent;
  if (who_am_i_ != kWhoAmIValue) return fault_ = SensorFault::wrong_id;
  if ((s = bus_.write(kPwrMgmt1, kPwrDeviceReset)) != BusStatus::ok) return fail(s);
  bus_.delay_ms(100);
  if ((s = bus_.write(kSignalPathReset, kSignalPathAll)) != BusStatus::ok) return fail(s);
  bus_.delay_ms(100);
  for (const Setting& set : kSettings)
    if ((s = bus_.write(set.reg, set.value)) != BusStatus::ok) return fail(s);
  for (const Setting& set : kSettings) {
    uint8_t v = 0;
    if ((s = bus_.read(set.reg, &v, 1)) != BusStatus::ok) return fail(s);
    if (v != set.value) return fault_ = SensorFault::config_failed;
  }
  return fault_ = SensorFault::none;
}

bool Mpu6000::read(int16_t (&acc)[3], int16_t (&gyro)[3], int16_t& temperature_centi) {
  using namespace mpu6000;
  if (fault_ != SensorFault::none) return false;
  uint8_t b[15];  // INT_STATUS, ACCEL_XOUT_H .. GYRO_ZOUT_L
  const BusStatus s = bus_.read(kIntStatus, b, sizeof b);
  if (s != BusStatus::ok) {
    ++counters_.bus_errors;
    fail(s);
    return false;
  }
  ++counters_.readings;
  if ((b[0] & kIntDataRdy) == 0) {
    ++counters_.stale;
  } else {
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
      acc_[i] = be16(b + 1 + 2 * i);
      gyro_[i] = be16(b + 9 + 2 * i);
      saturated = saturated || at_limit(acc_[i]) || at_limit(gyro_[i]);
    }
    if (saturated) ++counters_.saturated;
    // °C × 100 = raw × 100 / 340 + 3653, rounded to nearest.
    const int32_t raw = be16(b + 7);
    const int32_t scaled = raw * 100 * 2 / 340;
    temp_centi_ = static_cast<int16_t>((scaled + (scaled >= 0 ? 1 : -1)) / 2 + 3653);
  }
  for (int i = 0; i < 3; ++i) {
    acc[i] = acc_[i];
    gyro[i] = gyro_[i];
  }
  temperature_centi = temp_centi_;
  return true;
}

}  // namespace ahrs::stm32
