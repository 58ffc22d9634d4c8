#include "uart.hpp"

#include "regs.hpp"

namespace ahrs::mps2 {
namespace {

Mps2Uart* g_uart0 = nullptr;  // for the interrupt handlers, which take no argument

volatile uint32_t& uart0(uintptr_t offset) { return reg(uart::kUart0 + offset); }

}  // namespace

void Mps2Uart::start(uint32_t baud) {
  g_uart0 = this;
  uint32_t div = kSysClockHz / baud;
  if (div < 16) div = 16;  // the smallest divider the UART accepts
  uart0(uart::kCtrl) = 0;
  uart0(uart::kBaudDiv) = div;
  uart0(uart::kIntStatus) = uart::kIntTx | uart::kIntRx | uart::kIntTxOverrun | uart::kIntRxOverrun;
  uart0(uart::kState) = uart::kStateTxOverrun | uart::kStateRxOverrun;
  uart0(uart::kCtrl) = uart::kCtrlTxEnable | uart::kCtrlRxEnable | uart::kCtrlTxIntEnable |
                       uart::kCtrlRxIntEnable | uart::kCtrlRxOverrunIntEnable;
  nvic_clear_pending(irq::kUart0Rx);
  nvic_clear_pending(irq::kUart0Tx);
  nvic_clear_pending(irq::kUartOverrun);
  nvic_enable(irq::kUart0Rx);
  nvic_enable(irq::kUart0Tx);
  nvic_enable(irq::kUartOverrun);
}

size_t Mps2Uart::read(uint8_t* buf, size_t max) { return rx_.pop(buf, max); }

size_t Mps2Uart::write(const uint8_t* buf, size_t n) {
  const size_t queued = tx_.push(buf, n);
  // The handler is the only code that touches the data register: pending it starts the
  // transfer (or does nothing harmful if a byte is already on its way).
  if (queued > 0) nvic_set_pending(irq::kUart0Tx);
  return queued;
}

void Mps2Uart::on_rx_interrupt() {
  uart0(uart::kIntStatus) = uart::kIntRx;  // first, see the header
  while ((uart0(uart::kState) & uart::kStateRxFull) != 0) {
    const uint8_t b = static_cast<uint8_t>(uart0(uart::kData));
    ++counters_.rx_bytes;
    if (!rx_.push(b)) ++counters_.rx_dropped;
  }
}

void Mps2Uart::on_tx_interrupt() {
  // Cleared before feeding: the completion of the last byte written below raises it again,
  // which is what tells the next entry to continue.
  uart0(uart::kIntStatus) = uart::kIntTx;
  uint8_t b;
  while ((uart0(uart::kState) & uart::kStateTxFull) == 0 && tx_.pop(b)) {
    uart0(uart::kData) = b;
    ++counters_.tx_bytes;
  }
}

void Mps2Uart::on_overrun_interrupt() {
  const uint32_t state = uart0(uart::kState);
  if ((state & uart::kStateRxOverrun) != 0) ++counters_.rx_overruns;
  uart0(uart::kState) = state & (uart::kStateTxOverrun | uart::kStateRxOverrun);
  uart0(uart::kIntStatus) = uart::kIntTxOverrun | uart::kIntRxOverrun;
}

}  // namespace ahrs::mps2

// Vector table entries (startup.cpp).
extern "C" void uart0_rx_irq() { ahrs::mps2::g_uart0->on_rx_interrupt(); }
extern "C" void uart0_tx_irq() { ahrs::mps2::g_uart0->on_tx_interrupt(); }
extern "C" void uart_overrun_irq() { ahrs::mps2::g_uart0->on_overrun_interrupt(); }
