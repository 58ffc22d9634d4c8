// The schema's numbered migrations (migrations/NNN_name.sql, compiled in) and the rule both
// stores apply them by.
#pragma once
#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace ahrs::station {

struct Migration {
  int64_t number;
  std::string name;  // the file's name, for messages
  std::string sql;   // one or more statements both SQLite and PostgreSQL accept
};

// Every migration the program knows, by number (generated from migrations/*.sql).
const std::vector<Migration>& builtin_migrations();

// The table of applied numbers, in the SQL both databases accept.
extern const char* const k_schema_migrations_sql;

// The migrations of `all` not in `applied`, in number order. Throws a store error (naming
// `where`) when the database has a number this program does not know: a newer program
// upgraded it, and this one must not write rows it cannot describe.
std::vector<const Migration*> pending_migrations(const std::vector<Migration>& all,
                                                 const std::set<int64_t>& applied,
                                                 const std::string& where);

}  // namespace ahrs::station
