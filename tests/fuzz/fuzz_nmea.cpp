// libFuzzer: the reference compass's NMEA parser (daemon/swing). Bytes go through the line
// reader; every sentence parsed gives a heading in [0, 360), and the magnetic heading derived
// from it (with a declination for HDT) is in [0, 360) too.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ahrs/swing/nmea.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ahrs::swing::NmeaLineReader reader;
  for (size_t i = 0; i < size; ++i) {
    const auto line = reader.feed(static_cast<char>(data[i]));
    if (!line) continue;
    std::string why;
    const auto h = ahrs::swing::parse_nmea(*line, &why);
    if (!h) {
      if (why.empty()) std::abort();
      continue;
    }
    if (!(h->degrees >= 0.0 && h->degrees < 360.0)) std::abort();
    const double decl = static_cast<double>(data[i] % 61) - 30.0;
    const auto m = ahrs::swing::magnetic_heading(*h, decl, &why);
    if (!m || !(*m >= 0.0 && *m < 360.0)) std::abort();
  }
  return 0;
}
