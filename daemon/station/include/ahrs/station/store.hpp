// Where a station's results go: SQLite (a file, the default: DATA-DIR/station.sqlite) or
// PostgreSQL shared by several stations (postgresql://...). Both hold the same schema,
// created and upgraded by the numbered migrations in daemon/station/migrations.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ahrs/error.hpp"
#include "ahrs/station/result.hpp"

namespace ahrs::station {

// Every failure of a store is an ahrs::Error with Fault::store ("a store error" below): it
// names the database (never its password) and what failed.

class ResultStore {
 public:
  virtual ~ResultStore() = default;
  // Records one result in one transaction. A run_id already recorded is left as it is
  // (idempotent: a station that re-sends after a lost connection never doubles a row).
  // Returns true when the row is new. Throws a store error when the database cannot be reached.
  virtual bool put(const StationResult& r) = 0;
  // Every recorded run of this unit, from any station, oldest first.
  virtual std::vector<StationResult> history(const std::string& serial) = 0;
  // Every run of a batch, in the order recorded.
  virtual std::vector<StationResult> batch(const std::string& batch_id) = 0;
  // "sqlite:PATH" or "postgresql://user@host/db" (password elided): for messages.
  virtual std::string where() const = 0;
};

// Opens (and migrates) the store named by `target`: a URL postgresql://... or postgres://...,
// else a path of an SQLite file. Throws a store error.
std::unique_ptr<ResultStore> open_store(const std::string& target);

// True for postgresql://... and postgres://... (a shared database, open_store's URL targets).
bool is_postgres_url(const std::string& target);

}  // namespace ahrs::station
