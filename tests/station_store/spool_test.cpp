// The spool in front of a results store: results wait in files while the database is
// unreachable and go, oldest first and each once, when it returns.
#include "ahrs/station/spool.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "ahrs/station/result_json.hpp"
#include "sample.hpp"

namespace fs = std::filesystem;
using namespace ahrs::station;
using ahrs::station::test::full_result;

namespace {

// A database that can be switched off; it records what it was sent, in order.
struct FakeDb {
  bool up = true;
  int connects = 0;
  std::vector<std::string> order;
  std::map<std::string, StationResult> rows;
};

class FakeStore final : public ResultStore {
 public:
  explicit FakeStore(FakeDb& db) : db_(db) {}
  bool put(const StationResult& r) override {
    check();
    if (db_.rows.count(r.run_id) != 0) return false;
    db_.rows[r.run_id] = r;
    db_.order.push_back(r.run_id);
    return true;
  }
  std::vector<StationResult> history(const std::string&) override { return check(), all(); }
  std::vector<StationResult> batch(const std::string&) override { return check(), all(); }
  std::string where() const override { return "fake"; }

 private:
  void check() const {
    if (!db_.up) throw ahrs::Error(ahrs::Fault::store, "fake: unreachable");
  }
  std::vector<StationResult> all() const {
    std::vector<StationResult> out;
    for (const auto& id : db_.order) out.push_back(db_.rows.at(id));
    return out;
  }
  FakeDb& db_;
};

class SpoolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("station_spool_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::unique_ptr<SpoolStore> store() {
    return std::make_unique<SpoolStore>(dir_.string(), "fake",
                                        [this]() -> std::unique_ptr<ResultStore> {
                                          ++db_.connects;
                                          if (!db_.up)
                                            throw ahrs::Error(ahrs::Fault::store,
                                                              "fake: cannot connect");
                                          return std::make_unique<FakeStore>(db_);
                                        });
  }
  size_t files() const {
    size_t n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) n += e.path().extension() == ".json";
    return n;
  }
  fs::path dir_;
  FakeDb db_;
};

TEST_F(SpoolTest, SentResultsLeaveNoFile) {
  auto s = store();
  EXPECT_TRUE(s->put(full_result("a")));
  EXPECT_FALSE(s->put(full_result("a")));  // the database had it
  EXPECT_EQ(files(), 0u);
  EXPECT_EQ(db_.order, std::vector<std::string>{"a"});
}

TEST_F(SpoolTest, UnreachableDatabaseSpoolsThenFlushesOldestFirst) {
  db_.up = false;
  auto s = store();  // constructing never needs the database
  const std::vector<std::string> ids = {"run/3", "run 1", "run-2"};  // names that need escaping
  for (const auto& id : ids) EXPECT_TRUE(s->put(full_result(id)));
  EXPECT_EQ(s->pending(), 3u);
  EXPECT_EQ(files(), 3u);
  EXPECT_TRUE(s->put(full_result("run/3")));  // spooled twice: still one file
  EXPECT_EQ(files(), 3u);
  EXPECT_THROW(s->batch("x"), ahrs::Error);
  db_.up = true;
  EXPECT_EQ(s->flush(), 0u);
  EXPECT_EQ(db_.order, ids);  // in the order they were spooled
  EXPECT_EQ(files(), 0u);
  EXPECT_SAME_RESULT(db_.rows.at("run/3"), full_result("run/3"));
}

TEST_F(SpoolTest, ASpoolLeftByAnEarlierProcessIsSentByTheNext) {
  db_.up = false;
  store()->put(full_result("left-behind"));
  db_.up = true;
  auto s = store();
  EXPECT_EQ(s->pending(), 1u);
  s->put(full_result("next"));
  EXPECT_EQ(db_.order, (std::vector<std::string>{"left-behind", "next"}));
  EXPECT_EQ(s->pending(), 0u);
}

TEST_F(SpoolTest, AnUnreadableSpoolFileIsSetAsideNotDeleted) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "broken.json") << "{ not json";
  auto s = store();
  s->put(full_result("ok"));
  EXPECT_EQ(db_.order, std::vector<std::string>{"ok"});
  EXPECT_TRUE(fs::exists(dir_ / "broken.json.bad"));
}

// A station killed between writing a spool file's temporary and renaming it left
// NAME.json.tmp.PID behind, which no later station sent or removed: the spool never emptied
// (PgStoreTest's killed writer found it). A finished temporary of a process that is gone is
// a result: it is taken into the spool. A truncated one never was (its put() did not return)
// and is removed; one whose process still runs is that process's own and is left alone.
TEST_F(SpoolTest, TemporariesOfAKilledStationAreTakenOrRemovedNotLeft) {
  fs::create_directories(dir_);
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  ASSERT_GT(dead, 0);
  ASSERT_EQ(waitpid(dead, nullptr, 0), dead);
  const std::string gone = ".json.tmp." + std::to_string(dead);
  const nlohmann::json entry = {{"spooled_ns", 1}, {"result", result_to_json(full_result("done"))}};
  std::ofstream(dir_ / ("done" + gone)) << entry.dump(1) << "\n";
  std::ofstream(dir_ / ("half" + gone)) << entry.dump(1).substr(0, 40);
  const fs::path live = dir_ / ("live.json.tmp." + std::to_string(getpid()));
  std::ofstream(live) << "{";
  auto s = store();
  EXPECT_FALSE(fs::exists(dir_ / ("done" + gone)));
  EXPECT_FALSE(fs::exists(dir_ / ("half" + gone)));
  EXPECT_TRUE(fs::exists(live));
  s->put(full_result("next"));
  EXPECT_EQ(db_.order, (std::vector<std::string>{"done", "next"}));
  EXPECT_SAME_RESULT(db_.rows.at("done"), full_result("done"));
  EXPECT_EQ(s->pending(), 0u);
}

TEST_F(SpoolTest, ASpoolThatCannotBeCreatedIsAStoreErrorNamingIt) {
  try {
    SpoolStore s("/proc/station-spool", "fake", [] { return std::unique_ptr<ResultStore>(); });
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::store);
    EXPECT_NE(std::string(e.what()).find("/proc/station-spool"), std::string::npos) << e.what();
  }
}

}  // namespace
