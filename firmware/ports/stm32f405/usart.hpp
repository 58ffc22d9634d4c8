// USART1 (PA9 TX, PA10 RX, AF7) as the App's serial link at 921600 baud, 8N1:
//  - receive: the RXNE interrupt moves each byte into a ring buffer, which read() drains; an
//    overrun (ORE: a byte lost before the handler ran) is counted, and reading SR then DR, as
//    the handler does, clears it [RM0090 30.6.1];
//  - transmit: write() copies into a second ring, then feeds the data register for as long as
//    TXE says it is empty and enables the TXE interrupt for the rest; the handler continues
//    while the ring holds bytes and disables itself when it is empty. On silicon TXE clears at
//    each write, so the interrupt carries the stream; QEMU's USART sends a byte the moment DR is
//    written, keeps TXE set and never raises the TXE interrupt, so there write() itself moves
//    everything. The main loop calls flush() too, which does the same as write()'s feeding.
// Both calls are non-blocking, as hal.hpp requires.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "byte_ring.hpp"

namespace ahrs::stm32 {

inline constexpr uint32_t kUsartRxRing = 1024;  // > 3 maximal frames (275 B) of the host
inline constexpr uint32_t kUsartTxRing = 1024;
inline constexpr uint32_t kUsartBaud = 921600;

struct UsartCounters {
  uint32_t rx_bytes = 0;
  uint32_t rx_dropped = 0;   // ring full: the main loop fell more than 1 KB behind
  uint32_t rx_overruns = 0;  // the USART lost a byte before the handler ran
  uint32_t tx_bytes = 0;
};

// BRR for baud at the peripheral clock pclk_hz with OVER8 = 1 (a divider in eighths, which keeps
// the error at 921600 baud below 1% even from the 16 MHz HSI) [30.3.4].
uint32_t usart_brr_over8(uint32_t pclk_hz, uint32_t baud);

class Usart1 final : public ahrs::app::Uart {
 public:
  // Clocks GPIOA and USART1, puts PA9/PA10 on AF7 and starts the USART with its RX interrupt.
  // One instance only (the handler reaches it through a pointer the port keeps).
  void start(uint32_t pclk_hz, uint32_t baud);

  size_t read(uint8_t* buf, size_t max) override;
  size_t write(const uint8_t* buf, size_t n) override;
  // Feeds the data register from the ring while it is empty (see the header).
  void flush();

  bool rx_pending() const { return !rx_.empty(); }
  bool tx_pending() const { return !tx_.empty(); }
  const UsartCounters& counters() const { return counters_; }

  void on_interrupt();

 private:
  void feed();

  port::ByteRing<kUsartRxRing> rx_;
  port::ByteRing<kUsartTxRing> tx_;
  UsartCounters counters_{};
};

}  // namespace ahrs::stm32
