#include "pg_store.hpp"

#include <libpq-fe.h>

#include <cstdlib>
#include <memory>
#include <mutex>
#include <set>

#include "ahrs/hostcal/utc_time.hpp"
#include "fields.hpp"
#include "store_sql.hpp"

namespace ahrs::station {
namespace {

// Any key of the migrations' advisory lock, the same in every station program.
constexpr const char* k_migration_lock = "SELECT pg_advisory_xact_lock(5105147720261217)";

struct ResultDeleter {
  void operator()(PGresult* r) const { PQclear(r); }
};
using Result = std::unique_ptr<PGresult, ResultDeleter>;

struct ConnDeleter {
  void operator()(PGconn* c) const { PQfinish(c); }
};

std::string fmt_real(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class PgStore final : public ResultStore {
 public:
  PgStore(const std::string& url, const std::vector<Migration>& migrations)
      : where_(postgres_where(url)), password_(password_of(url)) {
    // A station must not hang on a database that does not answer: a timeout unless the URL
    // names its own (later values override earlier ones).
    const char* keys[] = {"connect_timeout", "dbname", nullptr};
    const char* values[] = {"10", url.c_str(), nullptr};
    conn_.reset(PQconnectdbParams(keys, values, 1));
    if (conn_ == nullptr) throw Error(Fault::store, where_ + ": cannot connect: out of memory");
    if (PQstatus(conn_.get()) != CONNECTION_OK) fail("cannot connect");
    migrate(migrations);
  }

  bool put(const StationResult& r) override {
    std::lock_guard lock(mu_);
    const std::vector<Cell> cells = to_cells(r);
    std::vector<std::string> text(cells.size());
    std::vector<const char*> params(cells.size(), nullptr);
    for (size_t i = 0; i < cells.size(); ++i) {
      if (const std::string* s = std::get_if<std::string>(&cells[i]))
        text[i] = *s;
      else if (const double* d = std::get_if<double>(&cells[i]))
        text[i] = fmt_real(*d);
      else
        continue;
      params[i] = text[i].c_str();
    }
    // One statement is one transaction: the row is there whole, or not at all.
    Result res = exec(insert_sql("$"), params, PGRES_COMMAND_OK, "insert");
    return std::string(PQcmdTuples(res.get())) == "1";
  }
  std::vector<StationResult> history(const std::string& serial) override {
    return select("serial", serial);
  }
  std::vector<StationResult> batch(const std::string& batch_id) override {
    return select("batch_id", batch_id);
  }
  std::string where() const override { return where_; }

 private:
  static std::string password_of(const std::string& url) {
    char* err = nullptr;
    PQconninfoOption* opts = PQconninfoParse(url.c_str(), &err);
    PQfreemem(err);
    std::string pw;
    for (PQconninfoOption* o = opts; o != nullptr && o->keyword != nullptr; ++o)
      if (std::string(o->keyword) == "password" && o->val != nullptr) pw = o->val;
    PQconninfoFree(opts);
    return pw;
  }

  // libpq's message, with the password (should a server ever quote it) elided.
  [[noreturn]] void fail(const std::string& what) {
    std::string msg = conn_ ? PQerrorMessage(conn_.get()) : "";
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    if (!password_.empty())
      for (size_t at; (at = msg.find(password_)) != std::string::npos;)
        msg.replace(at, password_.size(), "***");
    throw Error(Fault::store, where_ + ": " + what + ": " + msg);
  }

  // A connection lost since the last call (the server restarted) is re-made first.
  void ensure_connected() {
    if (PQstatus(conn_.get()) == CONNECTION_OK) return;
    PQreset(conn_.get());
    if (PQstatus(conn_.get()) != CONNECTION_OK) fail("cannot reconnect");
  }

  Result exec(const std::string& sql, const std::vector<const char*>& params, ExecStatusType want,
              const std::string& what) {
    // A connection the server closed (it restarted) shows only when used: then one retry on a
    // new connection, which is safe as every such statement is idempotent (insert by run_id, a
    // select).
    for (int attempt = 0;; ++attempt) {
      ensure_connected();
      Result res(PQexecParams(conn_.get(), sql.c_str(), static_cast<int>(params.size()), nullptr,
                              params.data(), nullptr, nullptr, 0));
      if (res != nullptr && PQresultStatus(res.get()) == want) return res;
      if (attempt > 0 || PQstatus(conn_.get()) == CONNECTION_OK) fail(what);
    }
  }
  Result exec(const std::string& sql, const std::string& what) {
    ensure_connected();
    // Without parameters: the simple protocol, which takes several statements (a migration).
    Result res(PQexec(conn_.get(), sql.c_str()));
    const ExecStatusType st = res ? PQresultStatus(res.get()) : PGRES_FATAL_ERROR;
    if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) fail(what);
    return res;
  }

  void migrate(const std::vector<Migration>& migrations) {
    exec("BEGIN", "begin");
    try {
      exec(k_migration_lock, "migration lock");
      exec(k_schema_migrations_sql, "schema_migrations");
      Result res = exec("SELECT number FROM schema_migrations", "schema_migrations");
      std::set<int64_t> applied;
      for (int i = 0; i < PQntuples(res.get()); ++i)
        applied.insert(std::strtoll(PQgetvalue(res.get(), i, 0), nullptr, 10));
      for (const Migration* m : pending_migrations(migrations, applied, where_)) {
        exec(m->sql, "migration " + m->name);
        const std::string number = std::to_string(m->number), now = hostcal::utc_now();
        exec("INSERT INTO schema_migrations (number, name, applied_utc) VALUES ($1, $2, $3)",
             {number.c_str(), m->name.c_str(), now.c_str()}, PGRES_COMMAND_OK, "schema_migrations");
      }
      exec("COMMIT", "commit");
    } catch (...) {
      Result(PQexec(conn_.get(), "ROLLBACK"));
      throw;
    }
  }

  std::vector<StationResult> select(const char* key, const std::string& value) {
    std::lock_guard lock(mu_);
    Result res = exec(select_sql(key, "$"), {value.c_str()}, PGRES_TUPLES_OK, "select");
    const std::vector<Column>& cols = result_columns();
    std::vector<StationResult> out;
    std::vector<Cell> cells(cols.size());
    for (int row = 0; row < PQntuples(res.get()); ++row) {
      for (size_t c = 0; c < cols.size(); ++c) {
        const int col = static_cast<int>(c);
        if (PQgetisnull(res.get(), row, col))
          cells[c] = std::monostate{};
        else if (cols[c].type == ColumnType::real)
          cells[c] = std::strtod(PQgetvalue(res.get(), row, col), nullptr);
        else
          cells[c] = std::string(PQgetvalue(res.get(), row, col),
                                 static_cast<size_t>(PQgetlength(res.get(), row, col)));
      }
      out.push_back(from_cells(cells));
    }
    return out;
  }

  std::string where_;
  std::string password_;
  std::unique_ptr<PGconn, ConnDeleter> conn_;
  std::mutex mu_;
};

}  // namespace

bool is_postgres_url(const std::string& target) {
  return target.rfind("postgresql://", 0) == 0 || target.rfind("postgres://", 0) == 0;
}

std::string postgres_where(const std::string& url) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(url.c_str(), &err);
  if (opts == nullptr) {
    PQfreemem(err);
    return "postgresql://(an unreadable URL)";
  }
  std::string user, host, port, db;
  for (PQconninfoOption* o = opts; o->keyword != nullptr; ++o) {
    const std::string k = o->keyword, v = o->val != nullptr ? o->val : "";
    if (k == "user") user = v;
    if (k == "host") host = v;
    if (k == "port") port = v;
    if (k == "dbname") db = v;
  }
  PQconninfoFree(opts);
  return "postgresql://" + (user.empty() ? "" : user + "@") + host +
         (port.empty() ? "" : ":" + port) + "/" + db;
}

std::unique_ptr<ResultStore> open_pg_store(const std::string& url,
                                           const std::vector<Migration>& migrations) {
  return std::make_unique<PgStore>(url, migrations);
}

}  // namespace ahrs::station
