#include "store_sql.hpp"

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

}  // namespace ahrs::station
