// The PostgreSQL results store: one database shared by several stations (libpq).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ahrs/station/store.hpp"
#include "migrations.hpp"

namespace ahrs::station {

// "postgresql://user@host:port/db": the URL without its password, for messages.
std::string postgres_where(const std::string& url);

// Connects and applies the migrations the database lacks (under an advisory lock, so stations
// starting at once migrate one after the other). Throws a store error naming postgres_where(url).
std::unique_ptr<ResultStore> open_pg_store(
    const std::string& url, const std::vector<Migration>& migrations = builtin_migrations());

}  // namespace ahrs::station
