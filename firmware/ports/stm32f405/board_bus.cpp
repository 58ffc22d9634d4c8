#include "board_bus.hpp"

#include "gpio.hpp"
#include "regs.hpp"

namespace ahrs::stm32 {
namespace {

volatile uint32_t& i2c1(uintptr_t offset) { return reg(i2c::kI2c1 + offset); }
volatile uint32_t& spi1(uintptr_t offset) { return reg(spi::kSpi1 + offset); }

void delay_with(ahrs::app::Clock& clock, uint32_t ms) {
  const uint64_t end = clock.now_us() + static_cast<uint64_t>(ms) * 1000;
  while (clock.now_us() < end) {
  }
}

constexpr uint32_t kSpiCsPin = 4;

// ADDR clears by a read of SR1 followed by a read of SR2 [27.6.6].
void clear_addr() {
  uint32_t sr = i2c1(i2c::kSr1);
  sr = i2c1(i2c::kSr2);
  (void)sr;
}

}  // namespace

void I2c1Bus::start(uint32_t pclk1_hz) {
  pclk1_hz_ = pclk1_hz;
  reg(rcc::kAhb1Enr) |= rcc::kAhb1EnrGpioB;
  reg(rcc::kApb1Enr) |= rcc::kApb1EnrI2c1;
  constexpr uint32_t kPins[] = {6, 7};
  for (const uint32_t pin : kPins)
    configure_pin(gpio::kGpioB, pin, {gpio::kModeAlternate, gpio::kAfI2c1, true, gpio::kPullUp});
  i2c1(i2c::kCr1) = i2c::kCr1Swrst;
  i2c1(i2c::kCr1) = 0;
  const uint32_t mhz = pclk1_hz / 1000000;
  i2c1(i2c::kCr2) = mhz;                      // FREQ
  i2c1(i2c::kCcr) = pclk1_hz / (2 * 100000);  // standard mode: T_high = T_low = CCR / PCLK1
  i2c1(i2c::kTrise) = mhz + 1;                // 1000 ns maximum rise time
  i2c1(i2c::kCr1) = i2c::kCr1Pe;
}

BusStatus I2c1Bus::fail(BusStatus s) {
  i2c1(i2c::kCr1) |= i2c::kCr1Stop;
  if (s == BusStatus::nack) {
    i2c1(i2c::kSr1) = ~i2c::kSr1Af;  // rc_w0: write 0 to clear
  } else {
    start(pclk1_hz_);  // a stuck state machine only leaves through a reset
  }
  return s;
}

BusStatus I2c1Bus::wait(uint32_t sr1_flag) {
  for (uint32_t i = 0; i < kBusPolls; ++i) {
    const uint32_t sr1 = i2c1(i2c::kSr1);
    if ((sr1 & sr1_flag) != 0) return BusStatus::ok;
    if ((sr1 & i2c::kSr1Af) != 0) return BusStatus::nack;
    if ((sr1 & (i2c::kSr1Berr | i2c::kSr1Arlo)) != 0) return BusStatus::timeout;
  }
  return BusStatus::timeout;
}

// START and the address; ADDR is left set (the caller clears it by reading SR1 then SR2).
BusStatus I2c1Bus::begin(bool read) {
  i2c1(i2c::kCr1) |= i2c::kCr1Start;
  BusStatus s = wait(i2c::kSr1Sb);
  if (s != BusStatus::ok) return s;
  i2c1(i2c::kDr) = static_cast<uint32_t>(address_ << 1) | (read ? 1u : 0u);
  return wait(i2c::kSr1Addr);
}

BusStatus I2c1Bus::write(uint8_t reg_address, uint8_t value) {
  BusStatus s = begin(false);
  if (s != BusStatus::ok) return fail(s);
  clear_addr();
  i2c1(i2c::kDr) = reg_address;
  if ((s = wait(i2c::kSr1Txe)) != BusStatus::ok) return fail(s);
  i2c1(i2c::kDr) = value;
  if ((s = wait(i2c::kSr1Btf)) != BusStatus::ok) return fail(s);
  i2c1(i2c::kCr1) |= i2c::kCr1Stop;
  return BusStatus::ok;
}

BusStatus I2c1Bus::read(uint8_t reg_address, uint8_t* buf, uint32_t n) {
  if (n == 0) return BusStatus::ok;
  BusStatus s = begin(false);
  if (s != BusStatus::ok) return fail(s);
  clear_addr();
  i2c1(i2c::kDr) = reg_address;
  if ((s = wait(i2c::kSr1Btf)) != BusStatus::ok) return fail(s);
  i2c1(i2c::kCr1) |= i2c::kCr1Ack;
  if ((s = begin(true)) != BusStatus::ok) return fail(s);
  // The ACK/STOP timing of the last byte must not be stretched by an interrupt.
  CriticalSection cs;
  if (n == 1) i2c1(i2c::kCr1) &= ~i2c::kCr1Ack;
  clear_addr();
  if (n == 1) i2c1(i2c::kCr1) |= i2c::kCr1Stop;
  for (uint32_t k = 0; k < n; ++k) {
    if ((s = wait(i2c::kSr1Rxne)) != BusStatus::ok) return fail(s);
    if (n >= 2 && k == n - 2) {
      // The last byte is being received: NACK it and stop after it.
      i2c1(i2c::kCr1) &= ~i2c::kCr1Ack;
      i2c1(i2c::kCr1) |= i2c::kCr1Stop;
    }
    buf[k] = static_cast<uint8_t>(i2c1(i2c::kDr));
  }
  return BusStatus::ok;
}

void I2c1Bus::delay_ms(uint32_t ms) { delay_with(clock_, ms); }

void Spi1Bus::start() {
  reg(rcc::kAhb1Enr) |= rcc::kAhb1EnrGpioA;
  reg(rcc::kApb2Enr) |= rcc::kApb2EnrSpi1;
  reg(gpio::kGpioA + gpio::kBsrr) = 1u << kSpiCsPin;  // deselected before it is an output
  configure_pin(gpio::kGpioA, kSpiCsPin, {gpio::kModeOutput, 0, false, 0});
  constexpr uint32_t kPins[] = {5, 6, 7};
  for (const uint32_t pin : kPins)
    configure_pin(gpio::kGpioA, pin, {gpio::kModeAlternate, gpio::kAfSpi1, false, gpio::kPullUp});
  spi1(spi::kCr1) = spi::kCr1Mstr | spi::kCr1BrDiv128 | spi::kCr1Cpol | spi::kCr1Cpha |
                    spi::kCr1Ssm | spi::kCr1Ssi;
  spi1(spi::kCr1) |= spi::kCr1Spe;
}

void Spi1Bus::select(bool on) {
  reg(gpio::kGpioA + gpio::kBsrr) = on ? (1u << (kSpiCsPin + 16)) : (1u << kSpiCsPin);
}

bool Spi1Bus::transfer(uint8_t out, uint8_t& in) {
  uint32_t i = 0;
  while ((spi1(spi::kSr) & spi::kSrTxe) == 0)
    if (++i == kBusPolls) return false;
  spi1(spi::kDr) = out;
  for (i = 0; (spi1(spi::kSr) & spi::kSrRxne) == 0;)
    if (++i == kBusPolls) return false;
  in = static_cast<uint8_t>(spi1(spi::kDr));
  return true;
}

BusStatus Spi1Bus::read(uint8_t reg_address, uint8_t* buf, uint32_t n) {
  select(true);
  uint8_t in = 0;
  bool ok = transfer(static_cast<uint8_t>(reg_address | 0x80), in);
  for (uint32_t k = 0; ok && k < n; ++k) ok = transfer(0, buf[k]);
  select(false);
  return ok ? BusStatus::ok : BusStatus::timeout;
}

BusStatus Spi1Bus::write(uint8_t reg_address, uint8_t value) {
  select(true);
  uint8_t in = 0;
  const bool ok = transfer(static_cast<uint8_t>(reg_address & 0x7F), in) && transfer(value, in);
  select(false);
  return ok ? BusStatus::ok : BusStatus::timeout;
}

void Spi1Bus::delay_ms(uint32_t ms) { delay_with(clock_, ms); }

}  // namespace ahrs::stm32
