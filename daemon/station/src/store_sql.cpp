#include "store_sql.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "fields.hpp"

namespace ahrs::station {

std::string insert_sql(const char* placeholder_prefix) {
  std::string values;
  for (size_t i = 1; i <= result_columns().size(); ++i)
    values += (i > 1 ? ", " : "") + std::string(placeholder_prefix) + std::to_string(i);
  return "INSERT INTO station_runs (" + column_list() + ") VALUES (" + values +
         ") ON CONFLICT (run_id) DO NOTHING";
}

std::string select_sql(const char* key, const char* placeholder_prefix) {
  const std::string order = std::string(key) == "serial" ? "started_utc" : "finished_utc";
  return "SELECT " + column_list() + " FROM station_runs WHERE " + key + " = " +
         placeholder_prefix + "1 ORDER BY " + order + ", run_id";
}

std::string store_utc_now() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

}  // namespace ahrs::station
