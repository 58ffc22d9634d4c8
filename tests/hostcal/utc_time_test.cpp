// The host side's one timestamp form: records, the station's results and its databases sort
// these as text, so the width and the truncation of the milliseconds are part of the contract.
#include "ahrs/hostcal/utc_time.hpp"

#include <gtest/gtest.h>

#include <regex>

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

TEST(UtcTime, NowHasTheSameForm) {
  static const std::regex form(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
  EXPECT_TRUE(std::regex_match(ahrs::hostcal::utc_now(), form)) << ahrs::hostcal::utc_now();
}

}  // namespace
