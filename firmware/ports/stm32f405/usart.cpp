#include "usart.hpp"

#include "gpio.hpp"
#include "regs.hpp"

namespace ahrs::stm32 {
namespace {

Usart1* g_usart1 = nullptr;  // for the interrupt handler, which takes no argument

volatile uint32_t& usart1(uintptr_t offset) { return reg(usart::kUsart1 + offset); }

}  // namespace

uint32_t usart_brr_over8(uint32_t pclk_hz, uint32_t baud) {
  // With OVER8 = 1, baud = pclk / (8 * USARTDIV): USARTDIV in eighths is pclk / baud, rounded.
  const uint32_t eighths = (pclk_hz + baud / 2) / baud;
  return ((eighths >> 3) << 4) | (eighths & 7u);
}

void Usart1::start(uint32_t pclk_hz, uint32_t baud) {
  g_usart1 = this;
  reg(rcc::kAhb1Enr) |= rcc::kAhb1EnrGpioA;
  reg(rcc::kApb2Enr) |= rcc::kApb2EnrUsart1;
  const uint32_t enabled = reg(rcc::kApb2Enr);  // read back: the clock is on before first use
  (void)enabled;
  constexpr uint32_t kPins[] = {9, 10};
  // Pulled up: an unwired RX idles instead of reading noise.
  for (const uint32_t pin : kPins)
    configure_pin(gpio::kGpioA, pin, {gpio::kModeAlternate, gpio::kAfUsart1, false, gpio::kPullUp});
  usart1(usart::kCr1) = 0;
  usart1(usart::kBrr) = usart_brr_over8(pclk_hz, baud);
  usart1(usart::kCr3) = 0;
  usart1(usart::kCr1) = usart::kCr1Over8 | usart::kCr1Ue | usart::kCr1Te | usart::kCr1Re |
                        usart::kCr1Rxneie;
  nvic_clear_pending(irq::kUsart1);
  nvic_enable(irq::kUsart1);
}

size_t Usart1::read(uint8_t* buf, size_t max) { return rx_.pop(buf, max); }

size_t Usart1::write(const uint8_t* buf, size_t n) {
  const size_t queued = tx_.push(buf, n);
  flush();
  return queued;
}

void Usart1::flush() {
  if (tx_.empty()) return;
  CriticalSection cs;  // the handler feeds too: one feeder at a time
  feed();
}

// Runs with the USART interrupt unable to preempt (masked, or inside the handler).
void Usart1::feed() {
  uint8_t b;
  while ((usart1(usart::kSr) & usart::kSrTxe) != 0 && tx_.pop(b)) {
    usart1(usart::kDr) = b;
    ++counters_.tx_bytes;
  }
  if (tx_.empty())
    usart1(usart::kCr1) &= ~usart::kCr1Txeie;
  else
    usart1(usart::kCr1) |= usart::kCr1Txeie;
}

void Usart1::on_interrupt() {
  for (;;) {
    const uint32_t sr = usart1(usart::kSr);
    if ((sr & (usart::kSrRxne | usart::kSrOre)) == 0) break;
    // Reading DR after SR clears RXNE and ORE; with ORE the byte in DR (the one received
    // before the lost one) is still valid [30.6.1].
    const uint8_t b = static_cast<uint8_t>(usart1(usart::kDr));
    if ((sr & usart::kSrOre) != 0) ++counters_.rx_overruns;
    ++counters_.rx_bytes;
    if (!rx_.push(b)) ++counters_.rx_dropped;
  }
  if ((usart1(usart::kCr1) & usart::kCr1Txeie) != 0) feed();
}

}  // namespace ahrs::stm32

// Vector table entry (startup.cpp).
extern "C" void usart1_irq() { ahrs::stm32::g_usart1->on_interrupt(); }
