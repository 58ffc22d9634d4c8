// A results store that survives a database it cannot reach: every result is first written
// atomically into a local spool directory (one JSON file per run_id), then sent; what could
// not be sent stays there and goes, oldest first, with the next put() or flush().
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ahrs/station/store.hpp"

namespace ahrs::station {

class SpoolStore final : public ResultStore {
 public:
  // Makes (or re-makes, after a failure) the database's store; throws a store error when it
  // cannot be reached.
  using Connect = std::function<std::unique_ptr<ResultStore>()>;

  // `where` names the database for messages (no password). Creates spool_dir; throws
  // a store error naming it when it cannot. A temporary a killed station left there is taken
  // into the spool when it holds a whole entry, else removed (logged either way).
  SpoolStore(std::string spool_dir, std::string where, Connect connect);

  // Spools r (a run_id already spooled keeps its first file), then flushes. Succeeds while the
  // database is unreachable (the result waits in the spool, logged). True unless the database
  // already had this run_id. Throws a store error only when the spool itself cannot be written.
  bool put(const StationResult& r) override;
  // Sends the spool, oldest first, deleting each file once its row is committed. Returns how
  // many results still wait (0: all sent). Never throws for an unreachable database.
  size_t flush();
  // The results waiting in the spool.
  size_t pending() const;
  // Flush, then the database's answer; throws a store error when it cannot be reached.
  std::vector<StationResult> history(const std::string& serial) override;
  std::vector<StationResult> batch(const std::string& batch_id) override;
  std::string where() const override { return where_; }
  const std::string& spool_dir() const { return dir_; }

 private:
  size_t send(const std::string* watch, bool* fresh);
  ResultStore& db();

  std::string dir_;
  std::string where_;
  Connect connect_;
  std::unique_ptr<ResultStore> db_;
};

// "postgresql://user@host/db" or "sqlite:PATH": how open_store's `target` is named in messages.
std::string store_where(const std::string& target);

// A SpoolStore over open_store(target), spooling in spool_dir. Never fails for an unreachable
// database.
std::unique_ptr<SpoolStore> open_spooled_store(const std::string& target,
                                               const std::string& spool_dir);

}  // namespace ahrs::station
