#include "nmea_out.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace ahrs::emu {
namespace {

double wrap360(double d) {
  d = std::fmod(d, 360.0);
  if (d < 0.0) d += 360.0;
  // Printed with one decimal: 359.96 would read as 360.0.
  return d >= 359.95 ? 0.0 : d;
}

}  // namespace

std::string nmea_sentence(NmeaSentence type, double magnetic_deg, double declination_deg) {
  char body[80];
  const double mag = wrap360(magnetic_deg);
  switch (type) {
    case NmeaSentence::hdm:
      std::snprintf(body, sizeof body, "HCHDM,%.1f,M", mag);
      break;
    case NmeaSentence::hdg:
      std::snprintf(body, sizeof body, "HCHDG,%.1f,0.0,E,%.1f,%c", mag, std::fabs(declination_deg),
                    declination_deg < 0.0 ? 'W' : 'E');
      break;
    case NmeaSentence::hdt:
      std::snprintf(body, sizeof body, "HEHDT,%.1f,T", wrap360(magnetic_deg + declination_deg));
      break;
  }
  unsigned sum = 0;
  for (const char* p = body; *p != '\0'; ++p) sum ^= static_cast<unsigned char>(*p);
  char out[96];
  std::snprintf(out, sizeof out, "$%s*%02X\r\n", body, sum);
  return out;
}

NmeaCompass::NmeaCompass(const std::string& link, NmeaSentence type, double rate_hz,
                         double declination_deg)
    : link_(link),
      type_(type),
      period_us_(static_cast<uint64_t>(1e6 / rate_hz + 0.5)),
      declination_(declination_deg) {
  pty_.open();
  point_link(link_, pty_.slave_path());
}

NmeaCompass::~NmeaCompass() { ::unlink(link_.c_str()); }

void NmeaCompass::service(uint64_t now_us, double mount_heading_deg) {
  if (now_us < next_us_) return;
  next_us_ = now_us + period_us_;
  const std::string s = nmea_sentence(type_, mount_heading_deg, declination_);
  // Non-blocking: with nobody reading, the tty buffer fills and sentences are dropped (one cut
  // short fails its checksum at the other end).
  (void)!::write(pty_.master_fd(), s.data(), s.size());
}

}  // namespace ahrs::emu
