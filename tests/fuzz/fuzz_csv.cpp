// libFuzzer: magcal's and the daemon's CSV reader (daemon/hostcal/src/csv.cpp). It returns a
// recording of finite samples or throws ahrs::Error with a message no longer than a few hundred
// bytes (an input field is never echoed whole) and without control characters.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const ahrs::hostcal::Recording r = ahrs::hostcal::parse_csv(in, "fuzz.csv");
    for (const auto& m : r.mag)
      for (int j = 0; j < 3; ++j)
        if (!std::isfinite(m[j])) std::abort();
  } catch (const ahrs::Error& e) {
    const std::string msg = e.what();
    if (msg.size() > 400) std::abort();
    for (char c : msg)
      if (static_cast<unsigned char>(c) < 0x20) std::abort();
  }
  return 0;
}
