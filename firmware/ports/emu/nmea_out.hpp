// --nmea-link PATH: a reference compass on a second pty, speaking NMEA 0183 heading sentences,
// so that a compass swing (ahrsctl swing --nmea PORT) can be tested against the emulator.
//
// The compass sits on the mount (the vehicle or the turntable), not on the board: it reports
// the mount's heading, so --mount-yaw shows up as the AHRS's index error. It is exact (no
// noise), rounded to 0.1° as such compasses print. Sentences, at --nmea-rate Hz of device
// time (default 10), each ended by CR LF:
//   HDM  $HCHDM,<magnetic>,M*hh
//   HDG  $HCHDG,<magnetic>,0.0,E,<|declination|>,<E|W>*hh   (deviation 0, variation)
//   HDT  $HEHDT,<true>,T*hh                                 (true = magnetic + declination)
// hh is the XOR of the characters between '$' and '*', two upper-case hex digits.
#pragma once
#include <cstdint>
#include <string>

#include "pty.hpp"

namespace ahrs::emu {

enum class NmeaSentence : uint8_t { hdm, hdg, hdt };

// One sentence with checksum and CR LF for this magnetic heading (degrees, any value: wrapped
// to [0, 360)).
std::string nmea_sentence(NmeaSentence type, double magnetic_deg, double declination_deg);

class NmeaCompass {
 public:
  // Opens the pty and points link at it. Throws std::runtime_error.
  NmeaCompass(const std::string& link, NmeaSentence type, double rate_hz, double declination_deg);
  ~NmeaCompass();

  // Sends a sentence when one is due at device time now_us, for this mount heading. Bytes the
  // pty cannot take (no reader) are dropped, as on a serial line nobody listens to.
  void service(uint64_t now_us, double mount_heading_deg);

  const std::string& slave_path() const { return pty_.slave_path(); }

 private:
  Pty pty_;
  std::string link_;
  NmeaSentence type_;
  uint64_t period_us_;
  uint64_t next_us_ = 0;
  double declination_;
};

}  // namespace ahrs::emu
