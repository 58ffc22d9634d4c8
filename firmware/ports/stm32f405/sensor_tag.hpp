// The board's sensors as the App sees them, with the model name extended by a note of the
// port's own state that `info` must show and that hal.hpp has no field for: "+hsi" when the
// clock tree fell back to the internal oscillator (clock_tree.hpp). E.g. "emu-rouv+hsi".
#pragma once
#include <cstdint>

#include "ahrs/hal/hal.hpp"

namespace ahrs::stm32 {

class TaggedSensors final : public ahrs::app::Sensors {
 public:
  TaggedSensors(ahrs::app::Sensors& inner, const char* tag) : inner_(inner), tag_(tag) {}

  ahrs::app::SensorInfo info() const override {
    ahrs::app::SensorInfo s = inner_.info();
    uint32_t n = 0;
    while (n < sizeof s.model - 1 && s.model[n] != '\0') ++n;
    for (const char* t = tag_; *t != '\0' && n < sizeof s.model - 1; ++t) s.model[n++] = *t;
    s.model[n] = '\0';
    return s;
  }
  bool read(uint64_t now_us, ahrs::app::SensorReading& out) override {
    return inner_.read(now_us, out);
  }

 private:
  ahrs::app::Sensors& inner_;
  const char* tag_;
};

}  // namespace ahrs::stm32
