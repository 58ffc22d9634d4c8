// Files written whole: the temporary's name is a contract with whoever cleans up after a killed
// writer (the station's spool takes or removes NAME.json.tmp.PID of a dead process), so the
// name written and the name read back are checked together.
#include "ahrs/hostcal/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ahrs/error.hpp"

namespace {

namespace fs = std::filesystem;
using ahrs::hostcal::parse_temporary;
using ahrs::hostcal::temporary_of;

TEST(AtomicFile, TheTemporaryNameIsReadBackAsItsTargetAndWriter) {
  const fs::path tmp = temporary_of("/spool/run-7.json", 4242);
  EXPECT_EQ(tmp.parent_path(), "/spool");  // beside its target: the rename stays atomic
  const auto t = parse_temporary(tmp.filename().string());
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->target, "run-7.json");
  EXPECT_EQ(t->pid, 4242);
  const auto dotted = parse_temporary("a.tmp.b.json.tmp.17");  // the last mark counts
  ASSERT_TRUE(dotted.has_value());
  EXPECT_EQ(dotted->target, "a.tmp.b.json");
  EXPECT_EQ(dotted->pid, 17);
}

TEST(AtomicFile, OtherNamesAreNoTemporaries) {
  for (const char* name : {"run-7.json", "run-7.json.tmp.", "run-7.json.tmp.12x", ".tmp.12",
                           "run-7.json.tmp.0", "run-7.json.tmp.1234567890", "run-7.json.bad"})
    EXPECT_FALSE(parse_temporary(name).has_value()) << name;
}

TEST(AtomicFile, WritesTheWholeContentAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("atomic_file_test." + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.json").string();
  ahrs::hostcal::write_file_atomic(path, "first\n");
  ahrs::hostcal::write_file_atomic(path, "second, longer\n");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "second, longer\n");
  EXPECT_FALSE(fs::exists(temporary_of(path, getpid())));
  EXPECT_THROW(ahrs::hostcal::write_file_atomic((dir / "no" / "such.json").string(), "x"),
               ahrs::Error);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

}  // namespace
