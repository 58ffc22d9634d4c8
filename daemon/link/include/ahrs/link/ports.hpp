// Serial ports of this machine, listed with libserialport: what `ahrsctl ports` shows and what
// `ahrsd --watch` polls to notice boards plugged in and removed. (libserialport only lists and
// describes ports here: the daemon opens them through Asio, which also handles pseudo-terminals,
// which libserialport cannot open.)
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ahrs/error.hpp"

namespace ahrs::link {

struct PortInfo {
  std::string name;          // /dev/ttyUSB0
  std::string description;   // libserialport's one-line description
  std::string transport;     // "usb", "native", "bluetooth"
  bool usb = false;
  int vid = -1, pid = -1;    // USB vendor and product id, -1 when not USB
  std::string manufacturer;  // USB strings, empty when unknown
  std::string product;
  std::string serial;
};

// Every port libserialport finds, sorted by name. Throws ahrs::Error (io) with
// libserialport's message when listing fails.
std::vector<PortInfo> list_ports();

}  // namespace ahrs::link
