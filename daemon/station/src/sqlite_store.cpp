#include "sqlite_store.hpp"

#include <sqlite3.h>

#include <mutex>
#include <set>

#include "ahrs/hostcal/utc_time.hpp"
#include "fields.hpp"
#include "store_sql.hpp"

namespace ahrs::station {
namespace {

class SqliteStore;

// One prepared statement; every error names the database.
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql, const std::string& where) : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK) fail("prepare");
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  void bind(int i, const Cell& c) {
    int rc = SQLITE_OK;
    if (const std::string* s = std::get_if<std::string>(&c))
      rc = sqlite3_bind_text(st_, i, s->data(), static_cast<int>(s->size()), SQLITE_TRANSIENT);
    else if (const double* d = std::get_if<double>(&c))
      rc = sqlite3_bind_double(st_, i, *d);
    else
      rc = sqlite3_bind_null(st_, i);
    if (rc != SQLITE_OK) fail("bind");
  }
  void bind_int(int i, int64_t v) {
    if (sqlite3_bind_int64(st_, i, v) != SQLITE_OK) fail("bind");
  }
  bool row() {  // true while a row is ready
    const int rc = sqlite3_step(st_);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) fail("step");
    return rc == SQLITE_ROW;
  }
  Cell cell(int col, ColumnType type) {
    if (sqlite3_column_type(st_, col) == SQLITE_NULL) return {};
    if (type == ColumnType::real) return sqlite3_column_double(st_, col);
    const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st_, col));
    return std::string(t, static_cast<size_t>(sqlite3_column_bytes(st_, col)));
  }
  int64_t integer(int col) { return sqlite3_column_int64(st_, col); }

 private:
  [[noreturn]] void fail(const char* what) {
    throw Error(Fault::store, where_ + ": " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  std::string where_;
  sqlite3_stmt* st_ = nullptr;
};

class SqliteStore final : public ResultStore {
 public:
  SqliteStore(const std::string& path, const std::vector<Migration>& migrations)
      : where_("sqlite:" + path) {
    const int rc =
        sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      throw Error(Fault::store, where_ + ": cannot open: " + msg);
    }
    try {
      // Several processes may share the file (a station and `history`): wait for a lock rather
      // than fail, and let readers run beside the writer.
      sqlite3_busy_timeout(db_, 15000);
      exec("PRAGMA journal_mode=WAL");
      migrate(migrations);
    } catch (...) {
      sqlite3_close(db_);
      throw;
    }
  }
  ~SqliteStore() override { sqlite3_close(db_); }
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  bool put(const StationResult& r) override {
    std::lock_guard lock(mu_);
    const std::vector<Cell> cells = to_cells(r);
    Txn txn(*this);
    Stmt st(db_, insert_sql("?"), where_);
    for (size_t i = 0; i < cells.size(); ++i) st.bind(static_cast<int>(i + 1), cells[i]);
    st.row();
    const bool fresh = sqlite3_changes(db_) > 0;
    txn.commit();
    return fresh;
  }
  std::vector<StationResult> history(const std::string& serial) override {
    return select("serial", serial);
  }
  std::vector<StationResult> batch(const std::string& batch_id) override {
    return select("batch_id", batch_id);
  }
  std::string where() const override { return where_; }

 private:
  // BEGIN IMMEDIATE takes the write lock at once: a migration or insert never half-applies and
  // two processes migrating the same file run one after the other.
  class Txn {
   public:
    explicit Txn(SqliteStore& s) : s_(s) { s_.exec("BEGIN IMMEDIATE"); }
    ~Txn() {
      if (!done_) sqlite3_exec(s_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }
    Txn(const Txn&) = delete;
    Txn& operator=(const Txn&) = delete;
    void commit() {
      s_.exec("COMMIT");
      done_ = true;
    }

   private:
    SqliteStore& s_;
    bool done_ = false;
  };

  void exec(const std::string& sql, const char* what = "exec") {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err != nullptr ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw Error(Fault::store, where_ + ": " + what + ": " + msg);
    }
  }

  void migrate(const std::vector<Migration>& migrations) {
    Txn txn(*this);
    exec(k_schema_migrations_sql, "schema_migrations");
    std::set<int64_t> applied;
    {
      Stmt st(db_, "SELECT number FROM schema_migrations", where_);
      while (st.row()) applied.insert(st.integer(0));
    }
    for (const Migration* m : pending_migrations(migrations, applied, where_)) {
      exec(m->sql, ("migration " + m->name).c_str());
      Stmt st(db_, "INSERT INTO schema_migrations (number, name, applied_utc) VALUES (?1, ?2, ?3)",
              where_);
      st.bind_int(1, m->number);
      st.bind(2, m->name);
      st.bind(3, hostcal::utc_now());
      st.row();
    }
    txn.commit();
  }

  std::vector<StationResult> select(const char* key, const std::string& value) {
    std::lock_guard lock(mu_);
    Stmt st(db_, select_sql(key, "?"), where_);
    st.bind(1, value);
    const std::vector<Column>& cols = result_columns();
    std::vector<StationResult> out;
    std::vector<Cell> cells(cols.size());
    while (st.row()) {
      for (size_t i = 0; i < cols.size(); ++i)
        cells[i] = st.cell(static_cast<int>(i), cols[i].type);
      out.push_back(from_cells(cells));
    }
    return out;
  }

  std::string where_;
  sqlite3* db_ = nullptr;
  std::mutex mu_;
};

}  // namespace

std::unique_ptr<ResultStore> open_sqlite_store(const std::string& path,
                                               const std::vector<Migration>& migrations) {
  return std::make_unique<SqliteStore>(path, migrations);
}

}  // namespace ahrs::station
