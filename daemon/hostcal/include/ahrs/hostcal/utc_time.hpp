// The one way the host side writes a moment in its records, logs and databases: UTC, ISO 8601
// with milliseconds ("2026-12-17T08:30:41.123Z"), which sorts as text in time order.
#pragma once
#include <chrono>
#include <string>

namespace ahrs::hostcal {

// t in UTC, ISO 8601 with milliseconds (truncated, never rounded up into the next second).
std::string utc_timestamp(std::chrono::system_clock::time_point t);

// utc_timestamp of now.
std::string utc_now();

}  // namespace ahrs::hostcal
