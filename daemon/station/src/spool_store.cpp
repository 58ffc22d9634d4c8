#include <fcntl.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ahrs/hostcal/atomic_file.hpp"
#include "ahrs/station/result_json.hpp"
#include "ahrs/station/spool.hpp"
#include "pg_store.hpp"

namespace ahrs::station {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A run_id as a file name, reversibly: characters other than [A-Za-z0-9._-] as %XX.
std::string file_name(const std::string& run_id) {
  static const char hex[] = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : run_id) {
    if (std::isalnum(c) || c == '.' || c == '_' || c == '-') {
      out += static_cast<char>(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out + ".json";
}

// The rename of a spooled file (or its removal) survives a power cut once its directory is
// on disk too.
void sync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

struct Spooled {
  int64_t spooled_ns;
  fs::path path;
  StationResult result;
};

// Every readable spooled result, oldest first. A file that does not parse is set aside as
// NAME.bad (kept, never deleted: it is someone's result) and logged.
std::vector<Spooled> read_spool(const std::string& dir) {
  std::vector<Spooled> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".json") continue;  // temporaries, .bad files
    try {
      std::ifstream in(e.path());
      std::stringstream text;
      text << in.rdbuf();
      const json j = json::parse(text.str());
      out.push_back({j.at("spooled_ns").get<int64_t>(), e.path(),
                     result_from_json(j.at("result"), e.path().string())});
    } catch (const std::exception& ex) {
      spdlog::error("spool: {}: unreadable ({}), set aside as .bad", e.path().string(), ex.what());
      fs::rename(e.path(), e.path().string() + ".bad", ec);
    }
  }
  std::sort(out.begin(), out.end(), [](const Spooled& a, const Spooled& b) {
    return a.spooled_ns != b.spooled_ns ? a.spooled_ns < b.spooled_ns : a.path < b.path;
  });
  return out;
}

// A station killed between writing a temporary and renaming it leaves NAME.json.tmp.PID. When
// that process is gone: a whole entry is taken into the spool (its result was written in full
// and is someone's calibration); a truncated one never was a result (its put() never returned,
// so the run was not recorded as stored) and is removed. A live process's temporary is its own.
void recover_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const auto tmp = hostcal::parse_temporary(e.path().filename().string());
    if (!tmp || fs::path(tmp->target).extension() != ".json") continue;
    const auto owner = static_cast<pid_t>(tmp->pid);
    if (::kill(owner, 0) == 0 || errno == EPERM) continue;
    const fs::path target = e.path().parent_path() / tmp->target;
    bool whole = false;
    try {
      std::ifstream in(e.path());
      std::stringstream text;
      text << in.rdbuf();
      const json j = json::parse(text.str());
      whole = j.contains("spooled_ns") && j.contains("result");
    } catch (const std::exception&) {
    }
    std::error_code rc;
    if (whole && !fs::exists(target)) {
      fs::rename(e.path(), target, rc);
      spdlog::warn("spool: {}: left by a station that stopped (pid {}), taken as {}",
                   e.path().string(), owner, target.filename().string());
    } else {
      fs::remove(e.path(), rc);
      spdlog::warn("spool: {}: {} left by a station that stopped (pid {}), removed",
                   e.path().string(), whole ? "a copy of a spooled result" : "unfinished", owner);
    }
  }
  sync_dir(dir);
}

}  // namespace

SpoolStore::SpoolStore(std::string spool_dir, std::string where, Connect connect)
    : dir_(std::move(spool_dir)), where_(std::move(where)), connect_(std::move(connect)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw Error(Fault::store,
                "spool " + dir_ + ": cannot create: " + (ec ? ec.message() : "not a directory"));
  recover_temporaries(dir_);
}

ResultStore& SpoolStore::db() {
  if (!db_) db_ = connect_();
  return *db_;
}

bool SpoolStore::put(const StationResult& r) {
  const fs::path path = fs::path(dir_) / file_name(r.run_id);
  if (!fs::exists(path)) {
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    const json j = {{"spooled_ns", now}, {"result", result_to_json(r)}};
    try {
      hostcal::write_file_atomic(path.string(), j.dump(1) + "\n");
    } catch (const Error& e) {
      throw Error(Fault::store, std::string("spool: ") + e.what());
    }
    sync_dir(dir_);
  }
  bool fresh = true;  // spooled and not yet known to the database: new as far as we know
  send(&r.run_id, &fresh);
  return fresh;
}

size_t SpoolStore::flush() { return send(nullptr, nullptr); }

size_t SpoolStore::pending() const { return read_spool(dir_).size(); }

size_t SpoolStore::send(const std::string* watch, bool* fresh) {
  const std::vector<Spooled> spooled = read_spool(dir_);
  size_t sent = 0;
  for (const Spooled& s : spooled) {
    bool is_new = false;
    try {
      is_new = db().put(s.result);
    } catch (const Error& e) {
      if (e.fault() != Fault::store) throw;
      // Unreachable (or refusing): everything from here on waits for the next put or flush.
      db_.reset();
      const size_t waiting = spooled.size() - sent;
      spdlog::warn("{}: {}; {} result(s) spooled in {}", where_, e.what(), waiting, dir_);
      return waiting;
    }
    if (watch != nullptr && s.result.run_id == *watch) *fresh = is_new;
    std::error_code ec;
    fs::remove(s.path, ec);  // committed: the database has it now
    ++sent;
  }
  if (sent > 0) sync_dir(dir_);
  return 0;
}

std::vector<StationResult> SpoolStore::history(const std::string& serial) {
  flush();
  return db().history(serial);
}

std::vector<StationResult> SpoolStore::batch(const std::string& batch_id) {
  flush();
  return db().batch(batch_id);
}

std::string store_where(const std::string& target) {
  return is_postgres_url(target) ? postgres_where(target) : "sqlite:" + target;
}

std::unique_ptr<SpoolStore> open_spooled_store(const std::string& target,
                                               const std::string& spool_dir) {
  return std::make_unique<SpoolStore>(spool_dir, store_where(target),
                                      [target] { return open_store(target); });
}

}  // namespace ahrs::station
