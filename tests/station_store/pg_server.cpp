#include "pg_server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace ahrs::station::test {
namespace fs = std::filesystem;

namespace {

constexpr const char* k_user = "station";  // the cluster's superuser (initdb -U)

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string PgServer::bin_dir() {
  std::string best;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const fs::path bin = e.path() / "bin";
    if (!fs::exists(bin / "initdb") || !fs::exists(bin / "pg_ctl")) continue;
    // Versions are numbers (13, 15, 16): the newest by value.
    if (best.empty() || std::atoi(e.path().filename().c_str()) >
                            std::atoi(fs::path(best).parent_path().filename().c_str()))
      best = bin.string();
  }
  return best;
}

// Runs a program to its end with its output in DIR/tool.log; as root, optionally as nobody.
int PgServer::run(const std::vector<std::string>& argv, bool as_server_user) const {
  const std::string log = dir_ + "/tool.log";
  const passwd* pw = (as_server_user && geteuid() == 0) ? getpwnam("nobody") : nullptr;
  if (as_server_user && geteuid() == 0 && pw == nullptr)
    throw std::runtime_error("PgServer: running as root and there is no user nobody");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("PgServer: fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    if (pw != nullptr &&
        (setgroups(0, nullptr) != 0 || setgid(pw->pw_gid) != 0 || setuid(pw->pw_uid) != 0))
      _exit(126);
    ::setenv("LC_ALL", "C", 1);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

PgServer::PgServer() : bin_(bin_dir()) {
  if (bin_.empty())
    throw std::runtime_error(
        "PgServer: no /usr/lib/postgresql/*/bin/initdb (scripts/setup installs postgresql)");
  char tmpl[] = "/tmp/station_pg_XXXXXX";
  if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("PgServer: mkdtemp failed");
  dir_ = tmpl;
  if (geteuid() == 0) {
    const passwd* pw = getpwnam("nobody");
    if (pw == nullptr || chown(dir_.c_str(), pw->pw_uid, pw->pw_gid) != 0)
      throw std::runtime_error("PgServer: cannot give " + dir_ + " to nobody");
  }
  std::random_device rd;
  port_ = 20000 + static_cast<int>(rd() % 40000);
  if (run({bin_ + "/initdb", "-D", dir_ + "/data", "-U", k_user, "-A", "trust", "-E", "UTF8",
           "--no-locale", "--no-sync"},
          true) != 0)
    throw std::runtime_error("PgServer: initdb failed:\n" + read_all(dir_ + "/tool.log"));
  start();
}

PgServer::~PgServer() {
  if (running_) {
    if (run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "immediate", "-w", "stop"}, true) != 0) {
      // The postmaster's pid is postmaster.pid's first line.
      std::ifstream pidfile(dir_ + "/data/postmaster.pid");
      long pid = 0;
      if (pidfile >> pid && pid > 1) ::kill(static_cast<pid_t>(pid), SIGKILL);
    }
  }
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void PgServer::start() {
  // Only the socket in our directory: no TCP, no fsync (a test's data need not survive a crash).
  const std::string opts = "-k " + dir_ + " -p " + std::to_string(port_) +
                           " -c listen_addresses= -c fsync=off -c max_connections=40";
  if (run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-l", dir_ + "/server.log", "-o", opts, "-w",
           "-t", "120", "start"},
          true) != 0)
    throw std::runtime_error("PgServer: pg_ctl start failed:\n" + read_all(dir_ + "/tool.log") +
                             read_all(dir_ + "/server.log"));
  running_ = true;
}

void PgServer::stop() {
  if (!running_) return;
  if (run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "fast", "-w", "-t", "120", "stop"},
          true) != 0)
    throw std::runtime_error("PgServer: pg_ctl stop failed:\n" + read_all(dir_ + "/tool.log"));
  running_ = false;
}

std::string PgServer::url(const std::string& db) const {
  return "postgresql://" + std::string(k_user) + "@/" + db + "?host=" + dir_ +
         "&port=" + std::to_string(port_);
}

std::string PgServer::create_database(const std::string& name) {
  query("postgres", "CREATE DATABASE " + name);
  return url(name);
}

std::vector<std::string> PgServer::query(const std::string& db, const std::string& sql) const {
  const std::string out = dir_ + "/query.out";
  std::error_code ec;
  fs::remove(out, ec);
  // psql as the test's own user (root may connect: trust authentication on the socket).
  const int rc = run({bin_ + "/psql", "-X", "-q", "-A", "-t", "-v", "ON_ERROR_STOP=1", "-h", dir_,
                      "-p", std::to_string(port_), "-U", k_user, "-d", db, "-o", out, "-c", sql},
                     false);
  if (rc != 0)
    throw std::runtime_error("psql " + sql + ": failed:\n" + read_all(dir_ + "/tool.log"));
  std::vector<std::string> rows;
  std::ifstream in(out);
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  return rows;
}

}  // namespace ahrs::station::test
