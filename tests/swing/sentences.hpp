// NMEA 0183 sentences for the tests, their checksum computed here independently of the parser
// (daemon/swing nmea.cpp): "$" body "*" two hex digits of the XOR of the body's bytes.
#pragma once
#include <cstdio>
#include <string>

namespace ahrs::swing::test {

inline std::string with_checksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X", sum);
  return "$" + body + buf;
}

// The same as a line of a serial stream.
inline std::string sentence(const std::string& body) { return with_checksum(body) + "\r\n"; }

}  // namespace ahrs::swing::test
