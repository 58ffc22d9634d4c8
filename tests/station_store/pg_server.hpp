// A real PostgreSQL server for a test: Debian's initdb and pg_ctl in a temporary directory,
// listening only on a Unix socket there (no TCP port, so nothing else on the machine can
// collide with it). As root (CI), the server runs as `nobody`: initdb refuses root.
#pragma once
#include <string>
#include <vector>

namespace ahrs::station::test {

class PgServer {
 public:
  // initdb and start; throws std::runtime_error with the tool's log on a failure.
  PgServer();
  // Stops the server (fast, then by SIGKILL of the postmaster if that fails) and removes the
  // directory.
  ~PgServer();
  PgServer(const PgServer&) = delete;
  PgServer& operator=(const PgServer&) = delete;

  void start();
  void stop();
  bool running() const { return running_; }

  // Creates a database (once per test) and returns its postgresql:// URL.
  std::string create_database(const std::string& name);
  std::string url(const std::string& db) const;
  // The first column of a query's rows, through psql (the test's independent view).
  std::vector<std::string> query(const std::string& db, const std::string& sql) const;

  // The directory of Debian's PostgreSQL programs (the newest version), empty if none.
  static std::string bin_dir();

 private:
  int run(const std::vector<std::string>& argv, bool as_server_user) const;

  std::string bin_;
  std::string dir_;
  int port_ = 0;
  bool running_ = false;
};

}  // namespace ahrs::station::test
