#include "board_sensors.hpp"

namespace ahrs::stm32 {
namespace {

class Text {
 public:
  explicit Text(char (&out)[24]) : out_(out) { out_[0] = '\0'; }
  Text& add(const char* s) {
    while (*s != '\0' && n_ + 1 < sizeof out_) out_[n_++] = *s++;
    out_[n_] = '\0';
    return *this;
  }
  Text& hex(uint8_t v) {
    const char d[] = {'0', 'x', "0123456789abcdef"[v >> 4], "0123456789abcdef"[v & 15], '\0'};
    return add(d);
  }

 private:
  char (&out_)[24];
  uint32_t n_ = 0;
};

void describe(Text& t, const char* which, SensorFault f, uint8_t id) {
  t.add(which).add(" ").add(sensor_fault_text(f));
  if (f == SensorFault::wrong_id) t.add(" ").hex(id);
}

}  // namespace

bool BoardSensors::init() {
  const SensorFault m = mag_.init();
  const SensorFault i = imu_.init();
  return m == SensorFault::none && i == SensorFault::none;
}

ahrs::app::SensorInfo BoardSensors::info() const {
  ahrs::app::SensorInfo s{};
  Text t(s.model);
  if (mag_.fault() == SensorFault::none && imu_.fault() == SensorFault::none) {
    t.add("lis3mdl+mpu6000");
  } else if (mag_.fault() != SensorFault::none) {
    describe(t, "mag", mag_.fault(), mag_.who_am_i());
  } else {
    describe(t, "imu", imu_.fault(), imu_.who_am_i());
  }
  s.mag_scale = lis3mdl::kMicroteslaPerCount;
  s.acc_scale = mpu6000::kGPerCount;
  s.gyro_scale = mpu6000::kDpsPerCount;
  s.mag_full_scale = lis3mdl::kFullScaleMicrotesla;
  s.acc_full_scale = mpu6000::kFullScaleG;
  s.gyro_full_scale = mpu6000::kFullScaleDps;
  return s;
}

bool BoardSensors::read(uint64_t, ahrs::app::SensorReading& out) {
  if (!mag_.read(out.mag)) return false;
  return imu_.read(out.acc, out.gyro, out.temperature_centi);
}

}  // namespace ahrs::stm32
