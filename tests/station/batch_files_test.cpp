// A board tested twice in one batch: the second attempt wrote its result.json over the first's
// but left the first's dataset, calibration and swing beside it, so the folder (and the report
// drawn from it) showed a failed retest with the plots of the earlier, passing attempt. Each
// attempt's files now stay together: the earlier ones move to earlier/RUN_ID/.
#include "batch_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using ahrs::station::set_aside_earlier_attempt;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class BatchFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("station_batch_files_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void attempt(const std::string& run_id, bool swung) {
    std::ofstream(dir_ / "result.json") << R"({"run_id": ")" << run_id << R"("})";
    std::ofstream(dir_ / "dataset.csv") << "mx,my,mz\n" << run_id << "\n";
    if (swung) std::ofstream(dir_ / "swing.csv") << run_id << "\n";
  }
  fs::path dir_;
};

TEST_F(BatchFiles, ARetestMovesTheEarlierAttemptsFilesAsideTogether) {
  attempt("run-1", true);
  const fs::path to = set_aside_earlier_attempt(dir_, "run-2");
  EXPECT_EQ(to, dir_ / "earlier" / "run-1");
  EXPECT_FALSE(fs::exists(dir_ / "result.json"));
  EXPECT_FALSE(fs::exists(dir_ / "swing.csv")) << "the retest must not show the first swing";
  EXPECT_NE(read(to / "result.json").find("run-1"), std::string::npos);
  EXPECT_NE(read(to / "swing.csv").find("run-1"), std::string::npos);
  EXPECT_NE(read(to / "dataset.csv").find("run-1"), std::string::npos);
  // The second attempt, then a third: each earlier one keeps its own folder.
  attempt("run-2", false);
  EXPECT_EQ(set_aside_earlier_attempt(dir_, "run-3"), dir_ / "earlier" / "run-2");
  EXPECT_FALSE(fs::exists(dir_ / "earlier" / "run-2" / "swing.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "earlier" / "run-1" / "swing.csv"));
}

TEST_F(BatchFiles, TheSameRunOrAnEmptyFolderIsLeftAsItIs) {
  EXPECT_EQ(set_aside_earlier_attempt(dir_, "run-1"), fs::path());
  attempt("run-1", true);
  EXPECT_EQ(set_aside_earlier_attempt(dir_, "run-1"), fs::path());
  EXPECT_TRUE(fs::exists(dir_ / "swing.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "earlier"));
}

TEST_F(BatchFiles, AnUnfinishedAttemptsResetLogIsMovedAsideToo) {
  std::ofstream(dir_ / "reset.log") << "power cycled\n";
  EXPECT_EQ(set_aside_earlier_attempt(dir_, "run-2"), dir_ / "earlier" / "unfinished");
  EXPECT_FALSE(fs::exists(dir_ / "reset.log"));
}

TEST_F(BatchFiles, AnUnreadableEarlierResultIsKeptNotOverwritten) {
  std::ofstream(dir_ / "result.json") << "{ half";
  const fs::path to = set_aside_earlier_attempt(dir_, "run-9");
  EXPECT_EQ(to, dir_ / "earlier" / "unreadable");
  EXPECT_EQ(read(to / "result.json"), "{ half");
}

}  // namespace
