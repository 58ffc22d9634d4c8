#include "batch_files.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ahrs/hostcal/atomic_file.hpp"

extern char** environ;

namespace ahrs::station {

namespace fs = std::filesystem;

fs::path board_dir(const std::string& batch_dir, const std::string& serial) {
  // A serial is the board's (at most 24 characters); one that could leave the folder is kept
  // inside it.
  std::string safe = serial;
  for (char& c : safe)
    if (c == '/' || c == '\0' || (c == '.' && safe.find_first_not_of('.') == std::string::npos)) c = '_';
  return fs::path(batch_dir) / "boards" / safe;
}

void write_atomic(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  hostcal::write_file_atomic(path.string(), text);  // flushed to disk before the rename
}

bool copy_atomic(const fs::path& src, const fs::path& dst) {
  std::ifstream in(src, std::ios::binary);
  if (!in) return false;
  std::stringstream s;
  s << in.rdbuf();
  write_atomic(dst, s.str());
  return true;
}

std::filesystem::path set_aside_earlier_attempt(const fs::path& dir, const std::string& run_id) {
  bool any = false;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) any = any || e.is_regular_file();
  if (!any) return {};
  std::string earlier;
  try {
    std::ifstream in(dir / "result.json");
    // No result: an attempt the station did not finish (killed during it) left its reset log.
    earlier = in ? nlohmann::json::parse(in).value("run_id", "") : "unfinished";
  } catch (const std::exception&) {
    earlier = "unreadable";  // still another attempt's: kept, not overwritten
  }
  if (earlier == run_id) return {};
  if (earlier.empty()) earlier = "unnamed";
  for (char& c : earlier)
    if (c == '/' || c == '\0') c = '_';
  fs::path to = dir / "earlier" / earlier;
  for (int n = 2; fs::exists(to); ++n) to = dir / "earlier" / (earlier + "-" + std::to_string(n));
  fs::create_directories(to);
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) fs::rename(e.path(), to / e.path().filename());
  return to;
}

int run_command(const std::string& cmd, const std::string& serial, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string a0 = "sh", a1 = "-c", a2 = cmd, a3 = "ahrs-station-reset", a4 = serial;
  char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), a4.data(), nullptr};
  pid_t pid = -1;
  const int err = posix_spawnp(&pid, "sh", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (err != 0) return 127;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void write_batch_json(const std::string& batch_dir, const BatchInfo& b,
                      const std::vector<StationResult>& results) {
  size_t pass = 0;
  for (const auto& r : results) pass += r.verdict == "PASS";
  nlohmann::ordered_json j{
      {"batch_id", b.batch_id},
      {"station", b.station},
      {"profile", {{"name", b.profile->name}, {"version", b.profile->version},
                   {"sha256", b.profile->sha256}, {"path", b.profile->path}, {"text", b.profile->text}}},
      {"started_utc", b.started_utc},
      {"finished_utc", b.finished_utc},
      {"store", b.store},
      {"reset", b.reset},
      {"counts", {{"boards", results.size()}, {"pass", pass}, {"fail", results.size() - pass},
                  {"yield", results.empty() ? 0.0 : 1.0 * pass / results.size()}}}};
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const auto& r : results)
    runs.push_back({{"serial", r.serial}, {"run_id", r.run_id}, {"verdict", r.verdict},
                    {"failed_step", r.failed_step}, {"reason", r.reason}});
  j["boards"] = runs;
  write_atomic(fs::path(batch_dir) / "batch.json", j.dump(2) + "\n");
}

}  // namespace ahrs::station
