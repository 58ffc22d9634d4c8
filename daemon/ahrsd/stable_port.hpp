// Stable names of serial ports: the udev rule (packaging/70-ahrsbench.rules) links each board's
// adapter as /dev/ahrs/SERIAL. --watch names a board by that link when one points at the port
// libserialport lists, so the board keeps its name across plug orders, and a board opened with
// --port under either name is not opened twice.
#pragma once
#include <string>

namespace ahrs::ahrsd {

inline constexpr const char* kStablePortDir = "/dev/ahrs";

// The entry of `dir` that resolves to the same device as `port`, else `port` itself.
std::string stable_port_name(const std::string& port, const std::string& dir = kStablePortDir);

// Whether two paths name the same device (through links); false when either does not exist.
bool same_port(const std::string& a, const std::string& b);

}  // namespace ahrs::ahrsd
