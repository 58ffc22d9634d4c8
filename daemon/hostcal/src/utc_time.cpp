#include "ahrs/hostcal/utc_time.hpp"

#include <cstdio>
#include <ctime>

namespace ahrs::hostcal {

std::string utc_timestamp(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  // floor, not duration_cast: before 1970 a cast would round the milliseconds toward zero
  // and print the wrong second.
  const auto since = floor<milliseconds>(t.time_since_epoch());
  const auto secs = floor<seconds>(since);
  const std::time_t tt = static_cast<std::time_t>(secs.count());
  const int ms = static_cast<int>((since - secs).count());
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

std::string utc_now() { return utc_timestamp(std::chrono::system_clock::now()); }

}  // namespace ahrs::hostcal
