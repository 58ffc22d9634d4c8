// The host side's one timestamp form: records, the station's results and its databases sort
// these as text, so the width and the truncation of the milliseconds are part of the contract.
#include "ahrs/hostcal/utc_time.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using std::chrono::milliseconds;
using std::chrono::system_clock;

system_clock::time_point at_ms(long long ms) { return system_clock::time_point(milliseconds(ms)); }

TEST(UtcTime, IsoWithMillisecondsInUtc) {
  EXPECT_EQ(ahrs::hostcal::utc_timestamp(at_ms(1797496241123)), "2026-12-17T08:30:41.123Z");
  EXPECT_EQ(ahrs::hostcal::utc_timestamp(at_ms(0)), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(ahrs::hostcal::utc_timestamp(at_ms(1835481599999)), "2028-02-29T23:59:59.999Z");
}

TEST(UtcTime, TruncatesAndNeverCarriesIntoTheNextSecond) {
  const auto t = at_ms(1797496241999) + std::chrono::microseconds(999);
  EXPECT_EQ(ahrs::hostcal::utc_timestamp(t), "2026-12-17T08:30:41.999Z");
  EXPECT_EQ(ahrs::hostcal::utc_timestamp(at_ms(-1)), "1969-12-31T23:59:59.999Z");
}

// Digits where the pattern has 'd', the other characters as they stand (no <regex>: GCC 12
// with ASan at -O2 warns maybe-uninitialized inside it, an error under -Werror).
bool has_form(const std::string& text, const std::string& pattern) {
  if (text.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool digit = text[i] >= '0' && text[i] <= '9';
    if (pattern[i] == 'd' ? !digit : text[i] != pattern[i]) return false;
  }
  return true;
}

TEST(UtcTime, NowHasTheSameForm) {
  const std::string now = ahrs::hostcal::utc_now();
  EXPECT_TRUE(has_form(now, "dddd-dd-ddTdd:dd:dd.dddZ")) << now;
  EXPECT_FALSE(has_form("2026-12-17T08:30:41.12Z", "dddd-dd-ddTdd:dd:dd.dddZ"));
  EXPECT_FALSE(has_form("2026-12-17 08:30:41.123Z", "dddd-dd-ddTdd:dd:dd.dddZ"));
}

}  // namespace
