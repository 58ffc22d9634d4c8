// A reference compass speaking NMEA 0183 heading sentences (HDG, HDM, HDT) on a serial port.
// Only bytes in and headings out, so the daemon and the tests share it (as gpsd's lexer).
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace ahrs::swing {

struct NmeaHeading {
  std::string talker;  // "HC", "HE", ...
  std::string type;    // "HDG", "HDM", "HDT"
  double degrees;      // as sent: magnetic for HDG (deviation applied) and HDM, true for HDT
  bool is_true;        // HDT
};

// Parses one sentence ("$HCHDM,123.4,M*hh", without CR LF). nullopt with *why set for: no '$',
// over 82 characters, a bad or missing checksum, a sentence that is not HDG/HDM/HDT, a missing or
// malformed heading.
std::optional<NmeaHeading> parse_nmea(std::string_view sentence, std::string* why);

// The magnetic heading of a parsed sentence. HDT is true heading: magnetic = true - declination
// (declination east positive), so a declination is required: nullopt with *why otherwise.
std::optional<double> magnetic_heading(const NmeaHeading& h, std::optional<double> declination_deg,
                                       std::string* why);

// Assembles sentences from a byte stream: CR and/or LF end a sentence; a line longer than NMEA's
// 82 characters is dropped whole and counted.
class NmeaLineReader {
 public:
  // Feeds one byte; returns a complete line when one ends.
  std::optional<std::string> feed(char c);
  std::size_t overlong() const { return overlong_; }

 private:
  std::string line_;
  bool discarding_ = false;
  std::size_t overlong_ = 0;
};

}  // namespace ahrs::swing
