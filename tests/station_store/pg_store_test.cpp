// The PostgreSQL results store on a real server (PgServer): the same round trip as SQLite,
// concurrent stations, a station killed and restarted, the server stopped mid-batch.
#include "pg_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <memory>
#include <thread>

#include "ahrs/station/spool.hpp"
#include "ahrs/station/store.hpp"
#include "pg_server.hpp"
#include "sample.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace ahrs::station;
using ahrs::station::test::failed_result;
using ahrs::station::test::full_result;
using ahrs::station::test::PgServer;

namespace {

class PgStoreTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      server_ = new PgServer();
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr) << error_;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    db_ = "t_" + std::to_string(++databases_);
    url_ = server_->create_database(db_);
    tmp_ = fs::temp_directory_path() / ("station_pg_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(tmp_);
    fs::create_directories(tmp_);
  }
  void TearDown() override {
    if (server_ != nullptr && !server_->running())
      server_->start();  // a test that stopped it and failed
    fs::remove_all(tmp_);
  }
  long count(const std::string& sql) const { return std::stol(server_->query(db_, sql).at(0)); }
  long rows_or_zero(const std::string& batch) const {
    try {
      return count("SELECT COUNT(*) FROM station_runs WHERE batch_id = '" + batch + "'");
    } catch (const std::exception&) {
      return 0;
    }
  }

  static PgServer* server_;
  static std::string error_;
  static int databases_;
  std::string db_, url_;
  fs::path tmp_;
};
PgServer* PgStoreTest::server_ = nullptr;
std::string PgStoreTest::error_;
int PgStoreTest::databases_ = 0;

// A writer process (writer.cpp), killed by the destructor unless it was waited for, so that a
// failing test leaves no writer behind.
class Writer {
 public:
  Writer(const std::string& url, const std::string& spool, const std::string& batch, int first,
         int n, int pause_ms) {
    const std::vector<std::string> argv = {
        STATION_STORE_WRITER,    url, spool, batch, std::to_string(first), std::to_string(n),
        std::to_string(pause_ms)};
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], nullptr, nullptr, args.data(), environ) != 0) pid_ = 0;
    EXPECT_GT(pid_, 0) << "cannot start " << STATION_STORE_WRITER;
  }
  ~Writer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  void kill() { ::kill(pid_, SIGKILL); }
  // Its exit status, 128 + the signal that ended it.
  int wait() {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = 0;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  pid_t pid_ = 0;
};

TEST_F(PgStoreTest, EveryFieldRoundTripsIncludingAbsentFigures) {
  const StationResult pass = full_result("run-1");
  const StationResult fail = failed_result("run-2", pass.serial);
  {
    auto store = open_store(url_);
    EXPECT_TRUE(store->put(pass));
    EXPECT_TRUE(store->put(fail));
    EXPECT_FALSE(store->put(pass));  // idempotent by run_id
  }
  auto store = open_store(url_);
  const auto rows = store->history(pass.serial);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_SAME_RESULT(rows[0], pass);
  EXPECT_SAME_RESULT(rows[1], fail);
  EXPECT_EQ(store->batch(pass.batch_id).size(), 2u);
  EXPECT_EQ(count("SELECT COUNT(*) FROM station_runs"), 2);
  EXPECT_EQ(server_->query(db_, "SELECT soft_iron_23 FROM station_runs WHERE run_id = 'run-1'"),
            std::vector<std::string>{"0.06"});
  EXPECT_EQ(server_->query(db_, "SELECT number FROM schema_migrations"),
            std::vector<std::string>{"1"});
}

TEST_F(PgStoreTest, MessagesNameTheDatabaseButNeverItsPassword) {
  const std::string url = url_;
  const std::string with_pw =
      "postgresql://station:s3cr3t-pw@/no_such_db" + url.substr(url.find('?'));
  try {
    open_store(with_pw);
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::store);
    const std::string msg = e.what();
    EXPECT_EQ(msg.find("s3cr3t-pw"), std::string::npos) << msg;
    EXPECT_NE(msg.find("postgresql://station@"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no_such_db"), std::string::npos) << msg;
  }
  EXPECT_EQ(postgres_where("postgres://u:pw@db.example:5433/line"),
            "postgresql://u@db.example:5433/line");
  EXPECT_EQ(store_where("postgres://u:pw@h/d"), "postgresql://u@h/d");
}

TEST_F(PgStoreTest, ThreeStationsAtOnceRecordEveryRunExactlyOnce) {
  // Each writes 60 runs of its own and the same 40 shared ones: 3 x 60 + 40 distinct runs.
  std::vector<std::unique_ptr<Writer>> writers;
  for (int w = 0; w < 3; ++w) {
    const std::string spool = (tmp_ / ("spool" + std::to_string(w))).string();
    writers.push_back(std::make_unique<Writer>(url_, spool, "B", 1000 * (w + 1), 60, 0));
    writers.push_back(std::make_unique<Writer>(url_, spool + "s", "B", 0, 40, 0));
  }
  for (auto& w : writers) EXPECT_EQ(w->wait(), 0);
  EXPECT_EQ(count("SELECT COUNT(*) FROM station_runs"), 3 * 60 + 40);
  EXPECT_EQ(count("SELECT COUNT(DISTINCT run_id) FROM station_runs"), 3 * 60 + 40);
  EXPECT_EQ(open_store(url_)->batch("B").size(), 3u * 60 + 40);
}

TEST_F(PgStoreTest, AStationKilledMidBatchAndRestartedLosesAndDoublesNothing) {
  const std::string spool = (tmp_ / "spool").string();
  Writer first(url_, spool, "K", 0, 200, 20);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  // Until the writer has migrated the database the table does not exist: 0 rows.
  while (rows_or_zero("K") < 20 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  first.kill();
  EXPECT_EQ(first.wait(), 128 + SIGKILL);
  const long before = count("SELECT COUNT(*) FROM station_runs");
  EXPECT_GE(before, 20);
  EXPECT_LT(before, 200) << "the writer finished before it was killed";
  // Restarted, it re-sends the whole batch.
  EXPECT_EQ(Writer(url_, spool, "K", 0, 200, 0).wait(), 0);
  EXPECT_EQ(count("SELECT COUNT(*) FROM station_runs"), 200);
  EXPECT_EQ(count("SELECT COUNT(DISTINCT run_id) FROM station_runs"), 200);
  EXPECT_TRUE(fs::is_empty(spool));
}

TEST_F(PgStoreTest, TheSpoolFillsWhileTheServerIsDownAndFlushesWhenItReturns) {
  auto store = open_spooled_store(url_, (tmp_ / "spool").string());
  auto put_range = [&](int from, int to) {
    for (int i = from; i < to; ++i) EXPECT_TRUE(store->put(full_result("S-" + std::to_string(i))));
  };
  put_range(0, 10);
  EXPECT_EQ(store->pending(), 0u);
  server_->stop();
  put_range(10, 25);  // each put succeeds locally
  EXPECT_EQ(store->pending(), 15u);
  EXPECT_EQ(store->flush(), 15u);
  EXPECT_THROW(store->history("SN-0001"), ahrs::Error);
  server_->start();
  EXPECT_EQ(count("SELECT COUNT(*) FROM station_runs"), 10);
  put_range(25, 30);  // the next put sends the spool first
  EXPECT_EQ(store->pending(), 0u);
  EXPECT_EQ(count("SELECT COUNT(*) FROM station_runs"), 30);
  EXPECT_EQ(count("SELECT COUNT(DISTINCT run_id) FROM station_runs"), 30);
  EXPECT_EQ(store->history("SN-0001").size(), 30u);
}

}  // namespace
