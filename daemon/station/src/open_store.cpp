#include "ahrs/station/store.hpp"
#include "pg_store.hpp"
#include "sqlite_store.hpp"

namespace ahrs::station {

std::unique_ptr<ResultStore> open_store(const std::string& target) {
  if (target.empty())
    throw Error(Fault::store, "results store: no database named (a path or a URL)");
  if (is_postgres_url(target)) return open_pg_store(target);
  return open_sqlite_store(target);
}

}  // namespace ahrs::station
