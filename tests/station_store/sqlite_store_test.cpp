// The SQLite results store: every field through the file and back, idempotent by run_id, the
// numbered migrations, and errors that name the file.
#include "sqlite_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "ahrs/station/result_json.hpp"
#include "ahrs/station/store.hpp"
#include "fields.hpp"
#include "sample.hpp"

namespace fs = std::filesystem;
using namespace ahrs::station;
using ahrs::station::test::failed_result;
using ahrs::station::test::full_result;

namespace {

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("station_sqlite_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path() const { return (dir_ / "station.sqlite").string(); }

  // The rows of a query's first column, read straight from the file.
  std::vector<std::string> column(const std::string& sql) const {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path().c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
    std::vector<std::string> out;
    while (st != nullptr && sqlite3_step(st) == SQLITE_ROW)
      out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
    sqlite3_finalize(st);
    sqlite3_close(db);
    return out;
  }

  fs::path dir_;
};

TEST_F(SqliteStoreTest, EveryFieldRoundTripsIncludingAbsentFigures) {
  const StationResult pass = full_result("run-1");
  const StationResult fail = failed_result("run-2", pass.serial);
  {
    auto store = open_store(path());
    EXPECT_TRUE(store->put(pass));
    EXPECT_TRUE(store->put(fail));
  }
  auto store = open_store(path());  // from the file, not from a cache
  const auto rows = store->history(pass.serial);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_SAME_RESULT(rows[0], pass);
  EXPECT_SAME_RESULT(rows[1], fail);
  EXPECT_FALSE(rows[1].hard_iron_ut.has_value());
  EXPECT_FALSE(rows[1].swing_rms_deg.has_value());
  EXPECT_EQ(store->batch(pass.batch_id).size(), 2u);
  EXPECT_EQ(store->where(), "sqlite:" + path());
}

TEST_F(SqliteStoreTest, FiguresAreColumnsNotBlobs) {
  auto store = open_store(path());
  store->put(full_result("run-1"));
  std::set<std::string> names;
  for (const std::string& n : column("SELECT name FROM pragma_table_info('station_runs')"))
    names.insert(n);
  std::set<std::string> expected;
  for (const Column& c : result_columns()) expected.insert(c.name);
  EXPECT_EQ(names, expected);  // the migration and the field table describe the same columns
  EXPECT_EQ(column("SELECT hard_iron_y_ut FROM station_runs"), std::vector<std::string>{"-3.25"});
  EXPECT_EQ(column("SELECT soft_iron_23 FROM station_runs"), std::vector<std::string>{"0.06"});
  const auto indexes = column("SELECT name FROM sqlite_master WHERE type = 'index' ORDER BY name");
  EXPECT_NE(std::find(indexes.begin(), indexes.end(), "station_runs_serial"), indexes.end());
  EXPECT_NE(std::find(indexes.begin(), indexes.end(), "station_runs_batch"), indexes.end());
}

TEST_F(SqliteStoreTest, RePutOfARunIdChangesNothing) {
  auto store = open_store(path());
  StationResult r = full_result("run-1");
  EXPECT_TRUE(store->put(r));
  StationResult again = r;
  again.verdict = "FAIL";  // a re-send never rewrites what was recorded
  EXPECT_FALSE(store->put(again));
  EXPECT_FALSE(store->put(r));
  const auto rows = store->batch(r.batch_id);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].verdict, "PASS");
  EXPECT_EQ(column("SELECT COUNT(*) FROM station_runs"), std::vector<std::string>{"1"});
}

TEST_F(SqliteStoreTest, HistoryIsOldestFirstAndBatchInFinishOrder) {
  auto store = open_store(path());
  const char* starts[] = {"2026-12-17T09:00:00.000Z", "2026-12-17T08:00:00.000Z",
                          "2026-12-17T08:30:00.000Z"};
  for (int i = 0; i < 3; ++i) {
    StationResult r = full_result("run-" + std::to_string(i));
    r.started_utc = starts[i];
    r.finished_utc = starts[2 - i];  // run-0 08:30, run-1 08:00, run-2 09:00
    store->put(r);
  }
  StationResult other = full_result("run-x", "SN-OTHER");
  other.batch_id = "B-other";
  store->put(other);
  std::vector<std::string> ids;
  for (const auto& r : store->history("SN-0001")) ids.push_back(r.run_id);
  EXPECT_EQ(ids, (std::vector<std::string>{"run-1", "run-2", "run-0"}));
  ids.clear();
  for (const auto& r : store->batch("B-2026-12-17-01")) ids.push_back(r.run_id);
  EXPECT_EQ(ids, (std::vector<std::string>{"run-1", "run-0", "run-2"}));  // 08:00, 08:30, 09:00
  EXPECT_TRUE(store->history("SN-NONE").empty());
}

TEST_F(SqliteStoreTest, MigratesAnEmptyFileOnceAndReopens) {
  std::ofstream(path()).close();  // an empty file: SQLite's empty database
  ASSERT_EQ(fs::file_size(path()), 0u);
  open_store(path())->put(full_result("run-1"));
  EXPECT_EQ(column("SELECT number FROM schema_migrations"), std::vector<std::string>{"1"});
  EXPECT_EQ(column("SELECT name FROM schema_migrations"),
            std::vector<std::string>{"001_station_runs.sql"});
  auto again = open_store(path());  // nothing re-applied (a CREATE TABLE twice would throw)
  EXPECT_EQ(again->history("SN-0001").size(), 1u);
  EXPECT_EQ(column("SELECT COUNT(*) FROM schema_migrations"), std::vector<std::string>{"1"});
}

TEST_F(SqliteStoreTest, UpgradesWithTheMigrationsItLacks) {
  std::vector<Migration> v1 = builtin_migrations();
  open_sqlite_store(path(), v1)->put(full_result("run-1"));
  std::vector<Migration> v2 = v1;
  v2.push_back({2, "002_test.sql",
                "ALTER TABLE station_runs ADD COLUMN note TEXT;\n"
                "UPDATE station_runs SET note = 'upgraded';"});
  auto store = open_sqlite_store(path(), v2);
  EXPECT_EQ(column("SELECT number FROM schema_migrations ORDER BY number"),
            (std::vector<std::string>{"1", "2"}));
  EXPECT_EQ(column("SELECT note FROM station_runs"), std::vector<std::string>{"upgraded"});
  EXPECT_EQ(store->history("SN-0001").size(), 1u);
  store.reset();
  // The older program refuses a schema it cannot describe.
  try {
    open_sqlite_store(path(), v1);
    FAIL() << "no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::store);
    EXPECT_NE(std::string(e.what()).find("migration 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path()), std::string::npos) << e.what();
  }
}

TEST_F(SqliteStoreTest, AFailedMigrationLeavesTheSchemaAsItWas) {
  std::vector<Migration> bad = builtin_migrations();
  bad.push_back({2, "002_bad.sql", "ALTER TABLE station_runs ADD COLUMN ok TEXT;\nNOT SQL;"});
  EXPECT_THROW(open_sqlite_store(path(), bad), ahrs::Error);
  open_store(path());
  EXPECT_EQ(column("SELECT number FROM schema_migrations"), std::vector<std::string>{"1"});
  for (const std::string& n : column("SELECT name FROM pragma_table_info('station_runs')"))
    EXPECT_NE(n, "ok");  // the migration's first statement was rolled back with it
}

// The message names the file and says what failed.
void expect_store_error(const std::string& target, const std::string& what) {
  try {
    open_store(target)->put(full_result("run-1"));
    FAIL() << target << ": no error";
  } catch (const ahrs::Error& e) {
    EXPECT_EQ(e.fault(), ahrs::Fault::store);
    const std::string msg = e.what();
    EXPECT_NE(msg.find(target), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST_F(SqliteStoreTest, ABadPathOrFileIsAStoreErrorNamingIt) {
  expect_store_error((dir_ / "no-such-dir" / "station.sqlite").string(), "cannot open");
  // /proc refuses new files even to root, which ignores a file's mode bits.
  expect_store_error("/proc/station-store-test.sqlite", "cannot open");
  std::ofstream(path()) << "this is not a database, it is a text file\n";
  expect_store_error(path(), "not a database");
  EXPECT_THROW(open_store(""), ahrs::Error);
}

TEST(StationResultJson, EveryFieldRoundTripsAndAbsentIsNull) {
  for (const StationResult& r : {full_result("run-1"), failed_result("run-2")}) {
    const nlohmann::json j = result_to_json(r);
    EXPECT_SAME_RESULT(result_from_json(nlohmann::json::parse(j.dump()), "test"), r);
  }
  const nlohmann::json j = result_to_json(failed_result("run-2"));
  EXPECT_TRUE(j.at("hard_iron_ut").is_null());
  EXPECT_TRUE(j.at("swing_rms_deg").is_null());
  EXPECT_EQ(result_to_json(full_result("r")).at("soft_iron").size(), 9u);
}

TEST(StationResultJson, WrongTypesNameTheFileAndKey) {
  nlohmann::json j = result_to_json(full_result("run-1"));
  j["hard_iron_ut"] = {1.0, 2.0};
  EXPECT_THROW(
      {
        try {
          result_from_json(j, "boards/SN1/result.json");
        } catch (const ahrs::Error& e) {
          EXPECT_EQ(e.fault(), ahrs::Fault::input);
          EXPECT_STREQ(e.what(),
                       "boards/SN1/result.json: hard_iron_ut: is not an array of 3 numbers");
          throw;
        }
      },
      ahrs::Error);
  j = result_to_json(full_result("run-1"));
  j["step_times_json"] = {{"identify", 1.5}};  // an object is accepted as its text
  EXPECT_EQ(result_from_json(j, "f").step_times_json, R"({"identify":1.5})");
  j["serial"] = 7;
  EXPECT_THROW(result_from_json(j, "f"), ahrs::Error);
}

}  // namespace
