#include "lis3mdl.hpp"

namespace ahrs::stm32 {
namespace {

SensorFault from_bus(BusStatus s) {
  return s == BusStatus::nack ? SensorFault::absent : SensorFault::bus_stuck;
}

bool at_limit(int16_t v) { return v == INT16_MAX || v == INT16_MIN; }

}  // namespace

const char* sensor_fault_text(SensorFault f) {
  switch (f) {
    case SensorFault::none:
      return "ok";
    case SensorFault::absent:
      return "absent";
    case SensorFault::wrong_id:
      return "wrong id";
    case SensorFault::bus_stuck:
      return "bus stuck";
    case SensorFault::config_failed:
      return "config failed";
  }
  return "?";
}

SensorFault Lis3mdl::init() {
  using namespace lis3mdl;
  BusStatus s = bus_.read(kWhoAmI, &who_am_i_, 1);
  if (s != BusStatus::ok) return fault_ = from_bus(s);
  if (who_am_i_ != kWhoAmIValue) return fault_ = SensorFault::wrong_id;
  s = bus_.write(kCtrlReg2, kCtrl2SoftRst);
  if (s != BusStatus::ok) return fault_ = from_bus(s);
  bus_.delay_ms(10);
  for (uint8_t i = 0; i < 5; ++i) {
    s = bus_.write(static_cast<uint8_t>(kCtrlReg1 + i), kConfig[i]);
    if (s != BusStatus::ok) return fault_ = from_bus(s);
  }
  uint8_t back[5];
  s = bus_.read(kCtrlReg1 | kAutoIncrement, back, 5);
  if (s != BusStatus::ok) return fault_ = from_bus(s);
  for (uint8_t i = 0; i < 5; ++i)
    if (back[i] != kConfig[i]) return fault_ = SensorFault::config_failed;
  return fault_ = SensorFault::none;
}

bool Lis3mdl::read(int16_t (&mag)[3]) {
  using namespace lis3mdl;
  if (fault_ != SensorFault::none) return false;
  uint8_t b[7];  // STATUS_REG, OUT_X_L .. OUT_Z_H
  const BusStatus s = bus_.read(kStatusReg | kAutoIncrement, b, 7);
  if (s != BusStatus::ok) {
    ++counters_.bus_errors;
    fault_ = from_bus(s);
    return false;
  }
  ++counters_.readings;
  if ((b[0] & kStatusZyxor) != 0) ++counters_.overruns;
  if ((b[0] & kStatusZyxda) == 0) {
    ++counters_.stale;
  } else {
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
      last_[i] = static_cast<int16_t>(static_cast<uint16_t>(b[1 + 2 * i] | (b[2 + 2 * i] << 8)));
      saturated = saturated || at_limit(last_[i]);
    }
    if (saturated) ++counters_.saturated;
  }
  for (int i = 0; i < 3; ++i) mag[i] = last_[i];
  return true;
}

}  // namespace ahrs::stm32
