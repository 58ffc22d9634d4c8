// The station's choice of results store: a shared database behind the local spool, so that a
// station that cannot reach it goes on recording; an SQLite file directly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "ahrs/station/spool.hpp"
#include "batch.hpp"
#include "sample.hpp"

namespace fs = std::filesystem;
using namespace ahrs::station;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(StationStore, APostgresqlTargetGoesThroughTheSpoolInTheDataDir) {
  const fs::path data = fresh_dir("station_store_select_pg");
  // Nothing listens on port 1: the database is unreachable, the result waits in the spool.
  auto store = open_station_store("postgresql://station@127.0.0.1:1/line", data.string());
  auto* spool = dynamic_cast<SpoolStore*>(store.get());
  ASSERT_NE(spool, nullptr) << store->where();
  EXPECT_EQ(spool->spool_dir(), (data / "spool").string());
  EXPECT_TRUE(store->put(test::full_result("B1-SN-0001-1")));
  EXPECT_EQ(spool->pending(), 1u);
  EXPECT_TRUE(fs::exists(data / "spool" / "B1-SN-0001-1.json"));
  EXPECT_EQ(spool->flush(), 1u);  // still unreachable: kept, not lost
  fs::remove_all(data);
}

TEST(StationStore, AnSqliteFileOrTheDefaultIsOpenedDirectly) {
  const fs::path data = fresh_dir("station_store_select_sqlite");
  auto def = open_station_store("", data.string());
  EXPECT_EQ(dynamic_cast<SpoolStore*>(def.get()), nullptr);
  EXPECT_NE(def->where().find((data / "station.sqlite").string()), std::string::npos) << def->where();
  auto file = open_station_store((data / "other.sqlite").string(), data.string());
  EXPECT_EQ(dynamic_cast<SpoolStore*>(file.get()), nullptr);
  EXPECT_TRUE(file->put(test::full_result("B1-SN-0001-1")));
  EXPECT_FALSE(fs::exists(data / "spool"));
  fs::remove_all(data);
}
