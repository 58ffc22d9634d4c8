// UART0 of the board (CMSDK APB UART) as the App's serial link, interrupt-driven both ways:
//  - receive: the RX interrupt moves every byte the UART holds into a ring buffer, which
//    read() drains. The handler clears the interrupt BEFORE it drains the data register: a byte
//    that arrives while it drains raises the interrupt again and is taken by the next entry,
//    whereas clearing after draining would wipe the request of a byte not yet read, and that
//    byte would sit unread until some later byte arrived (QEMU hands the next byte over the
//    moment DATA is read, so this is not hypothetical);
//  - transmit: write() copies into a second ring and pends the TX interrupt; the handler feeds
//    the data register whenever TXFULL is clear, so no byte is ever written over a byte not yet
//    sent, and bytes keep flowing while the main loop runs a GA slice.
// Both calls are non-blocking, as hal.hpp requires: read() returns what has arrived, write()
// what fit (the App's TxQueue keeps the rest and retries).
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/hal/hal.hpp"
#include "byte_ring.hpp"

namespace ahrs::mps2 {

inline constexpr uint32_t kUartRxRing = 1024;  // > 3 maximal frames (275 B) of the host
inline constexpr uint32_t kUartTxRing = 1024;

struct UartCounters {
  uint32_t rx_bytes = 0;
  uint32_t rx_dropped = 0;   // ring full: the main loop fell more than 1 KB behind
  uint32_t rx_overruns = 0;  // the UART lost a byte before the handler ran
  uint32_t tx_bytes = 0;
};

class Mps2Uart final : public ahrs::app::Uart {
 public:
  // Configures UART0 (8N1 at baud from the 25 MHz clock; QEMU ignores the rate) and enables its
  // interrupts. Only one instance may be started: the interrupt handlers reach it through a
  // pointer the port keeps.
  void start(uint32_t baud);

  size_t read(uint8_t* buf, size_t max) override;
  size_t write(const uint8_t* buf, size_t n) override;

  // True when received bytes wait in the ring (the main loop must not sleep then).
  bool rx_pending() const { return !rx_.empty(); }
  // True when bytes wait to be sent (the host is not reading as fast as the board writes).
  bool tx_pending() const { return !tx_.empty(); }
  const UartCounters& counters() const { return counters_; }

  // Interrupt handlers (uart.cpp's vector entries call these).
  void on_rx_interrupt();
  void on_tx_interrupt();
  void on_overrun_interrupt();

 private:
  port::ByteRing<kUartRxRing> rx_;
  port::ByteRing<kUartTxRing> tx_;
  UartCounters counters_{};
};

}  // namespace ahrs::mps2
