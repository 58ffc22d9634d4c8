#include "batch.hpp"

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "ahrs/station/spool.hpp"
#include "ahrs/station/store.hpp"
#include "batch_files.hpp"
#include "flow.hpp"

namespace ahrs::station {
namespace {

std::string batch_id_now() {
  std::string t = utc_now();  // 2026-12-17T08:30:41.123Z -> 20261217T083041Z-xxxxxx
  std::string compact;
  for (char c : t.substr(0, 19))
    if (c != '-' && c != ':') compact += c;
  std::random_device rd;
  char tag[8];
  std::snprintf(tag, sizeof tag, "%06x", rd() & 0xffffff);
  return compact + "Z-" + tag;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "station";
  return buf;
}

// "SERIAL LABEL" per line (a barcode scanner's output, bound to the serial it was scanned for).
std::map<std::string, std::string> read_scans(const std::string& path) {
  std::map<std::string, std::string> scans;
  if (path.empty()) return scans;
  std::ifstream in(path);
  if (!in) throw Error(Fault::input, "--scan " + path + ": cannot be read");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::istringstream s(line);
    std::string serial, label;
    if (!(s >> serial)) continue;
    std::getline(s >> std::ws, label);
    if (label.empty())
      throw Error(Fault::input,
                  "--scan " + path + ":" + std::to_string(n) + ": no label after the serial");
    scans[serial] = label;
  }
  return scans;
}

// Everything the batch's threads share.
struct Batch {
  const RunOptions& o;
  Profile profile;
  std::unique_ptr<ResultStore> store;
  Console console;
  FlowContext ctx;
  std::atomic<bool> interrupted{false}, finished{false};
  std::map<std::string, std::string> scans;
  std::mutex stdin_mutex;  // one operator prompt at a time
  std::mutex mutex;  // guards what follows, and the store
  std::map<std::string, BoardFlow*> active;
  std::vector<StationResult> results;
  std::map<std::string, int> attempts;
  std::vector<std::thread> threads;
  bool store_failed = false;

  Batch(const RunOptions& opt, Profile p, Console::Mode mode)
      : o(opt), profile(std::move(p)), console(mode, stdout) {}
};

// An operator scan: from the --scan file, else (the profile requires one) read from stdin, one
// board at a time.
std::string scan_for(Batch& b, const std::string& serial) {
  if (auto it = b.scans.find(serial); it != b.scans.end()) return it->second;
  if (!b.profile.scan_required) return "";
  std::lock_guard lock(b.stdin_mutex);
  b.console.note("prompt", "scan the label of " + serial + " (then Enter)", serial);
  std::string line;
  while (!b.interrupted.load()) {
    pollfd p{0, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    char c;
    const ssize_t n = ::read(0, &c, 1);
    if (n <= 0) break;
    if (c == '\n') break;
    if (c != '\r') line += c;
  }
  return line;
}

void test_board(Batch& b, const std::string& board) {
  std::string run_id;
  {
    std::lock_guard lock(b.mutex);
    run_id = b.ctx.batch_id + "-" + board + "-" + std::to_string(++b.attempts[board]);
  }
  BoardFlow flow(b.ctx, board, run_id);
  {
    std::lock_guard lock(b.mutex);
    b.active[board] = &flow;
  }
  StationResult r = flow.run();
  {
    std::lock_guard lock(b.mutex);
    b.active.erase(board);
  }
  b.console.verdict(r);
  std::lock_guard lock(b.mutex);
  try {
    b.store->put(r);
  } catch (const Error& e) {
    b.store_failed = true;
    b.console.note("error", std::string("the result was not recorded: ") + e.what(), r.serial);
  }
  b.results.push_back(std::move(r));
}

// Ctrl-C or SIGTERM (blocked in every thread, taken here): every run in flight is aborted.
void signal_thread(Batch& b, sigset_t set) {
  for (;;) {
    int sig = 0;
    if (::sigwait(&set, &sig) != 0) continue;
    if (sig == SIGUSR1 && b.finished.load()) return;
    if (sig != SIGINT && sig != SIGTERM) continue;
    b.interrupted = true;
    b.console.note("interrupted", "interrupted: cancelling the runs in flight");
    std::lock_guard lock(b.mutex);
    for (auto& [board, flow] : b.active)
      if (flow != nullptr) flow->abort();  // one not registered yet sees the flag itself
  }
}

// The boards to test now: online, not tested yet in this batch (with watch: or tested, then
// unplugged and plugged in again).
std::vector<std::string> new_boards(const ojson& boards, std::set<std::string>& seen,
                                    std::set<std::string>& gone, const std::set<std::string>& running) {
  std::vector<std::string> out;
  std::set<std::string> present;
  for (const auto& e : boards.value("boards", ojson::array())) {
    const std::string id = e.value("id", "");
    if (e.value("state", "") != "online") continue;
    present.insert(id);
    if (running.count(id) != 0) continue;
    if (seen.count(id) == 0 || gone.count(id) != 0) {
      seen.insert(id);
      gone.erase(id);
      out.push_back(id);
    }
  }
  for (const auto& id : seen)
    if (present.count(id) == 0 && running.count(id) == 0) gone.insert(id);
  return out;
}

std::set<std::string> running_boards(Batch& b) {
  std::lock_guard lock(b.mutex);
  std::set<std::string> s;
  for (const auto& [id, f] : b.active) s.insert(id);
  return s;
}

// Starts a thread per board; with watch, polls the daemon for boards plugged in.
void dispatch(Batch& b) {
  ahrsctl::Client client(b.o.socket);
  std::set<std::string> seen, gone;
  unsigned started = 0;
  const auto start = [&](const std::string& id) {
    ++started;
    {
      std::lock_guard lock(b.mutex);
      b.active[id] = nullptr;  // reserved until its flow registers
    }
    b.threads.emplace_back(test_board, std::ref(b), id);
  };
  if (!b.o.boards.empty()) {
    for (const auto& id : b.o.boards) start(id);
    return;
  }
  for (bool first = true; !b.interrupted.load(); first = false) {
    if (b.o.count > 0 && started >= b.o.count) return;
    const ojson boards = client.call("boards", ojson::object());
    for (const auto& id : new_boards(boards, seen, gone, running_boards(b)))
      if (b.o.count == 0 || started < b.o.count) start(id);
    if (first && started == 0 && !b.o.watch)
      throw Error(Fault::link, "the daemon has no board online to test", "no_board");
    if (!b.o.watch) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

// The results still waiting in the spool after one more flush; 0 without a spool.
size_t still_spooled(ResultStore& store) {
  auto* spool = dynamic_cast<SpoolStore*>(&store);
  return spool == nullptr ? 0 : spool->flush();
}

void finish(Batch& b, const std::string& started) {
  size_t spooled = 0;
  {
    std::lock_guard lock(b.mutex);
    spooled = still_spooled(*b.store);
  }
  BatchInfo info{b.ctx.batch_id, b.ctx.station, started, utc_now(), &b.profile, b.store->where(),
                 !b.o.reset_cmd.empty()};
  write_batch_json(b.ctx.batch_dir, info, b.results);
  size_t pass = 0;
  for (const auto& r : b.results) pass += r.verdict == "PASS";
  std::string text = "batch " + b.ctx.batch_id + ": " + std::to_string(b.results.size()) +
                     " boards, " + std::to_string(pass) + " PASS, " +
                     std::to_string(b.results.size() - pass) + " FAIL; records in " + b.ctx.batch_dir;
  if (spooled > 0)
    text += "; " + std::to_string(spooled) + " results still spooled for " + b.store->where() +
            " (sent by the next run)";
  b.console.event({{"event", "batch_finished"}, {"batch_id", b.ctx.batch_id}, {"text", text},
                   {"boards", b.results.size()}, {"pass", pass}, {"fail", b.results.size() - pass},
                   {"batch_dir", b.ctx.batch_dir}, {"store", b.store->where()},
                   {"spooled", spooled}});
}

int exit_code(const Batch& b) {
  if (b.interrupted.load()) return kExitInterrupted;
  if (b.store_failed) return kExitStore;
  for (const auto& r : b.results)
    if (r.verdict != "PASS") return kExitBoardFailed;
  return kExitPass;
}

}  // namespace

int run_batch(const RunOptions& o) {
  const bool tty = !o.json && ::isatty(1) != 0;
  Batch b(o, load_profile(o.profile),
          o.json ? Console::Mode::json
          : tty  ? Console::Mode::tty
                 : Console::Mode::plain);
  b.scans = read_scans(o.scan_file);
  const std::string data_dir = o.data_dir.empty() ? default_data_dir() : o.data_dir;
  std::filesystem::create_directories(data_dir);
  b.store = open_station_store(o.db, data_dir);
  FlowContext& c = b.ctx;
  c.profile = &b.profile;
  c.socket = o.socket;
  c.station = o.station.empty() ? host_name() : o.station;
  c.batch_id = batch_id_now();
  c.batch_dir = o.batch_dir.empty() ? data_dir + "/batches/" + c.batch_id : o.batch_dir;
  c.reset_cmd = o.reset_cmd;
  for (const std::string& item : o.nmea) {
    const size_t eq = item.find('=');
    c.nmea[item.substr(0, eq)] = item.substr(eq + 1);  // the form is checked by the option
  }
  c.reset_timeout_s = o.reset_timeout_s;
  c.console = &b.console;
  c.scan = [&b](const std::string& serial) { return scan_for(b, serial); };
  c.interrupted = &b.interrupted;
  std::filesystem::create_directories(c.batch_dir);
  // What an earlier run left in the spool goes first (a database that was down then).
  if (const size_t left = still_spooled(*b.store); left > 0)
    b.console.note("spool", std::to_string(left) + " results of earlier runs still spooled for " +
                                b.store->where());
  const std::string started = utc_now();
  b.console.event({{"event", "batch_started"}, {"batch_id", c.batch_id}, {"station", c.station},
                   {"profile", {{"name", b.profile.name}, {"version", b.profile.version},
                                {"sha256", b.profile.sha256}}},
                   {"text", "batch " + c.batch_id + " under profile " + b.profile.name + " " +
                                b.profile.version + (o.reset_cmd.empty() ? " (read back without a reset)" : "")}});
  // SIGINT and SIGTERM go to the signal thread only (blocked here, inherited by every thread).
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGUSR1}) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread sig(signal_thread, std::ref(b), set);
  std::optional<Error> dispatch_error;
  try {
    dispatch(b);
  } catch (const Error& e) {
    dispatch_error = e;
  }
  for (auto& t : b.threads) t.join();
  b.finished = true;
  ::pthread_kill(sig.native_handle(), SIGUSR1);
  sig.join();
  finish(b, started);
  if (dispatch_error && !b.interrupted.load()) throw *dispatch_error;
  return exit_code(b);
}

int exit_code_of(const Error& e) {
  // The daemon's codes that have an exit of their own here (the others go by their fault).
  if (e.code() == "no_board" || e.code() == "board_not_found") return kExitNoBoard;
  switch (e.fault()) {
    case Fault::usage:
    case Fault::input: return kExitUsage;
    case Fault::link: return kExitNoDaemon;
    case Fault::store: return kExitStore;
    case Fault::interrupted: return kExitInterrupted;
    case Fault::refused:
    case Fault::failed:
    case Fault::io:
    case Fault::internal: return kExitBoardFailed;
  }
  return kExitBoardFailed;
}

std::string default_data_dir() {
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && x[0] != '\0')
    return std::string(x) + "/ahrs-station";
  if (const char* h = std::getenv("HOME"); h != nullptr && h[0] != '\0')
    return std::string(h) + "/.local/share/ahrs-station";
  return "./ahrs-station-data";
}

std::string default_store(const std::string& data_dir) { return data_dir + "/station.sqlite"; }

std::unique_ptr<ResultStore> open_station_store(const std::string& target,
                                                const std::string& data_dir) {
  if (target.empty()) return open_store(default_store(data_dir));
  if (is_postgres_url(target)) return open_spooled_store(target, data_dir + "/spool");
  return open_store(target);
}

}  // namespace ahrs::station
