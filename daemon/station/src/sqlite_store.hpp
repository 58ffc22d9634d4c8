// The SQLite results store: one file, the station's default (DATA-DIR/station.sqlite).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ahrs/station/store.hpp"
#include "migrations.hpp"

namespace ahrs::station {

// Opens or creates the file and applies the migrations it lacks (tests pass their own list).
std::unique_ptr<ResultStore> open_sqlite_store(
    const std::string& path, const std::vector<Migration>& migrations = builtin_migrations());

}  // namespace ahrs::station
