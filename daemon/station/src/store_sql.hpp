// What the SQLite and PostgreSQL stores share: their statements (the same SQL apart from the
// placeholders) and the store's clock.
#pragma once
#include <string>

namespace ahrs::station {

// "INSERT INTO station_runs (...) VALUES (P1, P2, ...) ON CONFLICT (run_id) DO NOTHING", with
// the placeholders placeholder(1), placeholder(2)...: "?1" for SQLite, "$1" for PostgreSQL.
std::string insert_sql(const char* placeholder_prefix);
// SELECT every column WHERE `key` = the first placeholder, in the store's order: a unit's
// history by start time (oldest first), a batch by finish time (the order the station recorded
// its boards, which a spool's late flush does not change), ties by run_id.
std::string select_sql(const char* key, const char* placeholder_prefix);

}  // namespace ahrs::station
