// Pin set-up [RM0090 8.4]: one pin of one GPIO port in a mode, with its alternate function,
// output type and pull.
#pragma once
#include <cstdint>

#include "regs.hpp"

namespace ahrs::stm32 {

struct PinConfig {
  uint32_t mode;        // gpio::kMode*
  uint32_t af = 0;      // alternate function number (mode alternate only)
  bool open_drain = false;
  uint32_t pull = 0;    // 0 none, gpio::kPullUp
};

inline void set_pin_field(uintptr_t address, uint32_t pin, uint32_t bits, uint32_t value) {
  const uint32_t shift = (pin % (32 / bits)) * bits;
  const uint32_t mask = ((1u << bits) - 1) << shift;
  reg(address) = (reg(address) & ~mask) | (value << shift);
}

inline void configure_pin(uintptr_t port, uint32_t pin, const PinConfig& c) {
  set_pin_field(port + (pin < 8 ? gpio::kAfrl : gpio::kAfrh), pin, 4, c.af);
  set_pin_field(port + gpio::kOtyper, pin, 1, c.open_drain ? 1 : 0);
  set_pin_field(port + gpio::kOspeedr, pin, 2, gpio::kSpeedHigh);
  set_pin_field(port + gpio::kPupdr, pin, 2, c.pull);
  set_pin_field(port + gpio::kModer, pin, 2, c.mode);
}

}  // namespace ahrs::stm32
