#include "migrations.hpp"

#include <algorithm>

#include "ahrs/station/store.hpp"

namespace ahrs::station {

const char* const k_schema_migrations_sql =
    "CREATE TABLE IF NOT EXISTS schema_migrations ("
    " number BIGINT PRIMARY KEY, name TEXT NOT NULL, applied_utc TEXT NOT NULL)";

std::vector<const Migration*> pending_migrations(const std::vector<Migration>& all,
                                                 const std::set<int64_t>& applied,
                                                 const std::string& where) {
  int64_t known = 0;
  for (const Migration& m : all) known = std::max(known, m.number);
  for (const int64_t n : applied)
    if (std::none_of(all.begin(), all.end(), [n](const Migration& m) { return m.number == n; }))
      throw Error(Fault::store, where + ": the schema has migration " + std::to_string(n) +
                                    ", which this program does not know (it knows up to " +
                                    std::to_string(known) +
                                    "): a newer station program upgraded it");
  std::vector<const Migration*> out;
  for (const Migration& m : all)
    if (applied.count(m.number) == 0) out.push_back(&m);
  std::sort(out.begin(), out.end(),
            [](const Migration* a, const Migration* b) { return a->number < b->number; });
  return out;
}

}  // namespace ahrs::station
