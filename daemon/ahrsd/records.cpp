#include "records.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <vector>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/atomic_file.hpp"

namespace ahrs::ahrsd {
namespace fs = std::filesystem;

namespace {

// A run.json's final status: its "status" when that is a string other than "running", else "".
std::string final_status(const ojson& run) {
  if (!run.is_object()) return "";
  const auto s = run.find("status");
  if (s == run.end() || !s->is_string() || s->get<std::string>() == "running") return "";
  return s->get<std::string>();
}

// The rename of an atomic write is durable only once its directory is on disk too.
void sync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &st_, nullptr) != SQLITE_OK)
      throw Error(Fault::io, std::string("index: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(st_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  void bind(int i, const std::string& s) {
    sqlite3_bind_text(st_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void bind(int i, int64_t v) { sqlite3_bind_int64(st_, i, v); }
  // SQLITE_ROW or SQLITE_DONE; throws on an error.
  int step() {
    const int rc = sqlite3_step(st_);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE)
      throw Error(Fault::io, std::string("index: ") + sqlite3_errmsg(db_));
    return rc;
  }
  std::string text(int col) {
    const unsigned char* t = sqlite3_column_text(st_, col);
    return t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }
  int64_t integer(int col) { return sqlite3_column_int64(st_, col); }
  bool null(int col) { return sqlite3_column_type(st_, col) == SQLITE_NULL; }

 private:
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
};

RunRecord row_record(Statement& s, const std::string& data_dir) {
  RunRecord r;
  r.number = s.integer(0);
  r.run_id = s.text(1);
  r.serial = s.text(2);
  r.kind = s.text(3);
  r.dir = data_dir + "/" + s.text(4);
  return r;
}

}  // namespace

std::string safe_name(const std::string& s) {
  std::string out = s.empty() ? std::string("unknown") : s;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  if (out == "." || out == "..") out = "_";
  return out;
}

std::string dataset_csv(const core::Dataset& d) {
  // The preamble says what a count is (hostcal csv.hpp), so magcal fit reads the file as the
  // board's exact dataset: counts and scales.
  char line[96];
  std::string out = "# ahrsbench dataset: the board's samples in counts\n";
  std::snprintf(line, sizeof line, "# mag: counts of %.9g uT\n", static_cast<double>(d.mag_scale));
  out += line;
  if (d.acc_scale > 0.0f)
    std::snprintf(line, sizeof line, "# acc: counts of %.9g g\n", static_cast<double>(d.acc_scale));
  else
    std::snprintf(line, sizeof line, "# acc: none\n");
  out += line;
  out += "mx,my,mz,ax,ay,az\n";
  out.reserve(out.size() + d.count * 40);
  for (uint32_t i = 0; i < d.count; ++i) {
    const core::RawSample& s = d.samples[i];
    std::snprintf(line, sizeof line, "%d,%d,%d,%d,%d,%d\n", s.mag[0], s.mag[1], s.mag[2], s.acc[0],
                  s.acc[1], s.acc[2]);
    out += line;
  }
  return out;
}

Records::Records(std::string data_dir) : dir_(std::move(data_dir)) {
  std::error_code ec;
  fs::create_directories(dir_ + "/boards", ec);
  if (ec) throw Error(Fault::io, "data dir " + dir_ + ": " + ec.message());
  dir_ = fs::absolute(dir_).lexically_normal().string();
  if (!dir_.empty() && dir_.back() == '/') dir_.pop_back();
  const std::string db = dir_ + "/index.sqlite";
  if (sqlite3_open(db.c_str(), &db_) != SQLITE_OK) {
    const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(Fault::io, "index " + db + ": " + why);
  }
  sqlite3_busy_timeout(db_, 2000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec("CREATE TABLE IF NOT EXISTS runs ("
       " number INTEGER PRIMARY KEY AUTOINCREMENT,"
       " run_id TEXT NOT NULL UNIQUE, serial TEXT NOT NULL, kind TEXT NOT NULL,"
       " dir TEXT NOT NULL, started_utc TEXT NOT NULL, finished_utc TEXT,"
       " status TEXT NOT NULL, method TEXT, dataset_id INTEGER, boot_id INTEGER, seed INTEGER,"
       " verified TEXT, stored_utc TEXT)");
  // Added with the swing runs: an index from before gets the column.
  {
    Statement cols(db_, "SELECT 1 FROM pragma_table_info('runs') WHERE name = 'linked_run'");
    if (cols.step() != SQLITE_ROW) exec("ALTER TABLE runs ADD COLUMN linked_run TEXT");
  }
  // Why a run ended as it did (a failed run's reason): an older index gets the column.
  {
    Statement cols(db_, "SELECT 1 FROM pragma_table_info('runs') WHERE name = 'reason'");
    if (cols.step() != SQLITE_ROW) exec("ALTER TABLE runs ADD COLUMN reason TEXT");
  }
  exec("CREATE INDEX IF NOT EXISTS runs_board ON runs(serial, boot_id, dataset_id)");
}

Records::~Records() { sqlite3_close(db_); }

void Records::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw Error(Fault::io, "index " + dir_ + "/index.sqlite: " + why);
  }
}

RunRecord Records::begin_run(const std::string& serial, const std::string& kind) {
  static std::random_device device;
  const std::string now = utc_now();
  std::string stamp;  // 20261214T051800Z
  for (char c : now.substr(0, 19))
    if (c != '-' && c != ':') stamp += c;
  char tag[16];
  std::snprintf(tag, sizeof tag, "%06x", device() & 0xffffffu);
  RunRecord r;
  r.run_id = stamp + "Z-" + tag;
  r.serial = serial;
  r.kind = kind;
  const std::string rel = "boards/" + safe_name(serial) + "/" + r.run_id;
  r.dir = dir_ + "/" + rel;
  std::error_code ec;
  fs::create_directories(r.dir, ec);
  if (ec) throw Error(Fault::io, r.dir + ": cannot create: " + ec.message());
  sync_dir(fs::path(r.dir).parent_path().string());
  Statement s(db_, "INSERT INTO runs(run_id, serial, kind, dir, started_utc, status) "
                   "VALUES(?, ?, ?, ?, ?, 'running')");
  s.bind(1, r.run_id);
  s.bind(2, serial);
  s.bind(3, kind);
  s.bind(4, rel);
  s.bind(5, now);
  s.step();
  r.number = sqlite3_last_insert_rowid(db_);
  return r;
}

int Records::close_unfinished(const std::string& reason) {
  std::vector<std::pair<RunRecord, std::string>> open;
  {
    Statement s(db_, "SELECT number, run_id, serial, kind, dir, started_utc FROM runs WHERE "
                     "status = 'running'");
    while (s.step() == SQLITE_ROW) {
      RunRecord r;
      r.number = s.integer(0);
      r.run_id = s.text(1);
      r.serial = s.text(2);
      r.kind = s.text(3);
      r.dir = dir_ + "/" + s.text(4);
      open.emplace_back(std::move(r), s.text(5));
    }
  }
  for (const auto& [r, started] : open) {
    ojson run;
    try {
      std::ifstream in(r.dir + "/run.json");
      run = ojson::parse(in);
    } catch (const std::exception&) {
      run = nullptr;
    }
    if (const std::string ended = final_status(run); !ended.empty()) {
      // The run ended and wrote its run.json, but ahrsd stopped before the index had it
      // (RunLog::finish writes run.json first): the index takes the run's own record.
      RunUpdate u;
      u.status = ended;
      const auto why = run.find("reason");
      if (why != run.end() && why->is_string()) u.reason = why->get<std::string>();
      u.finished = true;
      update(r, u);
      continue;
    }
    RunUpdate u;
    u.status = "interrupted";
    u.reason = reason;
    u.finished = true;
    update(r, u);
    if (!run.is_object()) {
      run = ojson{{"run_id", r.run_id}, {"kind", r.kind}, {"board", r.serial},
                  {"started_utc", started}};
    }
    run["status"] = "interrupted";
    run["finished_utc"] = utc_now();
    run["reason"] = reason;
    std::error_code ec;
    fs::create_directories(r.dir, ec);
    write_json(r, "run.json", run);
  }
  return static_cast<int>(open.size());
}

void Records::update(const RunRecord& r, const RunUpdate& u) {
  std::string sql = "UPDATE runs SET number = number";
  if (u.status) sql += ", status = :status";
  if (u.method) sql += ", method = :method";
  if (u.dataset_id) sql += ", dataset_id = :dataset_id";
  if (u.boot_id) sql += ", boot_id = :boot_id";
  if (u.seed) sql += ", seed = :seed";
  if (u.verified) sql += ", verified = :verified";
  if (u.stored_utc) sql += ", stored_utc = :stored_utc";
  if (u.linked_run) sql += ", linked_run = :linked_run";
  if (u.reason) sql += ", reason = :reason";
  if (u.finished) sql += ", finished_utc = :finished";
  sql += " WHERE number = :number";
  Statement s(db_, sql.c_str());
  int i = 1;
  if (u.status) s.bind(i++, *u.status);
  if (u.method) s.bind(i++, *u.method);
  if (u.dataset_id) s.bind(i++, *u.dataset_id);
  if (u.boot_id) s.bind(i++, *u.boot_id);
  if (u.seed) s.bind(i++, *u.seed);
  if (u.verified) s.bind(i++, *u.verified);
  if (u.stored_utc) s.bind(i++, *u.stored_utc);
  if (u.linked_run) s.bind(i++, *u.linked_run);
  if (u.reason) s.bind(i++, *u.reason);
  if (u.finished) s.bind(i++, utc_now());
  s.bind(i, r.number);
  s.step();
}

void Records::write_text(const RunRecord& r, const std::string& name, const std::string& text) {
  hostcal::write_file_atomic(r.dir + "/" + name, text);
  sync_dir(r.dir);
}

void Records::write_json(const RunRecord& r, const std::string& name, const ojson& j) {
  write_text(r, name, j.dump(2) + "\n");
}

std::optional<RunRecord> Records::find(const std::string& serial, uint32_t boot_id,
                                       uint32_t dataset_id, const std::string& kind) {
  Statement s(db_, "SELECT number, run_id, serial, kind, dir FROM runs WHERE serial = ? AND "
                   "boot_id = ? AND dataset_id = ? AND kind = ? ORDER BY number DESC LIMIT 1");
  s.bind(1, serial);
  s.bind(2, static_cast<int64_t>(boot_id));
  s.bind(3, static_cast<int64_t>(dataset_id));
  s.bind(4, kind);
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return row_record(s, dir_);
}

std::optional<RunRecord> Records::find_number(const std::string& serial, int64_t number) {
  Statement s(db_, "SELECT number, run_id, serial, kind, dir FROM runs WHERE serial = ? AND "
                   "number = ?");
  s.bind(1, serial);
  s.bind(2, number);
  if (s.step() != SQLITE_ROW) return std::nullopt;
  return row_record(s, dir_);
}

namespace {

// The columns of a listed run, in row_json's order (a literal, joined to each query's tail).
#define AHRSD_RUN_COLUMNS                                                                    \
  "SELECT number, run_id, serial, kind, dir, started_utc, finished_utc, status, method, "     \
  "dataset_id, seed, verified, stored_utc, linked_run, reason, boot_id FROM runs "

ojson row_json(Statement& s, const std::string& data_dir) {
  auto opt_text = [&](int c) { return s.null(c) ? ojson(nullptr) : ojson(s.text(c)); };
  auto opt_int = [&](int c) { return s.null(c) ? ojson(nullptr) : ojson(s.integer(c)); };
  return ojson{{"number", s.integer(0)},
               {"run_id", s.text(1)},
               {"serial", s.text(2)},
               {"kind", s.text(3)},
               {"dir", data_dir + "/" + s.text(4)},
               {"started_utc", s.text(5)},
               {"finished_utc", opt_text(6)},
               {"status", s.text(7)},
               {"method", opt_text(8)},
               {"dataset_id", opt_int(9)},
               {"seed", opt_int(10)},
               {"verified", opt_text(11)},
               {"stored_utc", opt_text(12)},
               {"linked_run", opt_text(13)},
               {"reason", opt_text(14)},
               {"boot_id", opt_int(15)}};
}

}  // namespace

ojson Records::list(const std::string& serial, int limit) {
  Statement s(db_, serial.empty() ? AHRSD_RUN_COLUMNS "WHERE ? = '' ORDER BY number DESC LIMIT ?"
                                  : AHRSD_RUN_COLUMNS "WHERE serial = ? ORDER BY number DESC LIMIT ?");
  s.bind(1, serial);
  s.bind(2, static_cast<int64_t>(limit));
  ojson out = ojson::array();
  while (s.step() == SQLITE_ROW) out.push_back(row_json(s, dir_));
  return out;
}

ojson Records::row(const RunRecord& r) {
  Statement s(db_, AHRSD_RUN_COLUMNS "WHERE number = ?");
  s.bind(1, r.number);
  if (s.step() != SQLITE_ROW) return ojson::object();
  return row_json(s, dir_);
}

}  // namespace ahrs::ahrsd
