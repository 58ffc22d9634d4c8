// ahrsd's configuration file (CLI11's config support): what the command line takes, with the
// command line winning; a bad file is a usage error naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "options.hpp"

namespace {

namespace fs = std::filesystem;
using ahrs::ahrsd::DaemonOptions;

fs::path write_conf(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("ahrsd_conf_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

int parse(std::vector<std::string> args, DaemonOptions& o) {
  args.insert(args.begin(), "ahrsd");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return ahrs::ahrsd::parse_options(static_cast<int>(argv.size()), argv.data(), o);
}

TEST(AhrsdConfig, FileGivesWhatTheCommandLineTakesAndTheCommandLineWins) {
  const fs::path conf = write_conf("ok", "# a comment\nport = [\"/dev/ahrs/A1\", \"/dev/ahrs/B2\"]\n"
                                         "log-level = debug\nretries = 5\nwatch = true\n"
                                         "baud = 57600\n");
  DaemonOptions o;
  ASSERT_EQ(parse({"--config", conf.string(), "--retries", "7", "--data-dir", "/tmp/x"}, o), -1);
  EXPECT_EQ(o.ports, (std::vector<std::string>{"/dev/ahrs/A1", "/dev/ahrs/B2"}));
  EXPECT_EQ(o.log_level, "debug");
  EXPECT_TRUE(o.watch);
  EXPECT_EQ(o.baud, 57600u);
  EXPECT_EQ(o.retries, 7u);  // the command line wins
  DaemonOptions p;
  ASSERT_EQ(parse({"--config", conf.string(), "--port", "/dev/ttyUSB3", "--data-dir", "/tmp/x"}, p), -1);
  EXPECT_EQ(p.ports, (std::vector<std::string>{"/dev/ttyUSB3"}));  // not merged with the file's
  fs::remove(conf);
}

TEST(AhrsdConfig, FileValuesAreCheckedLikeTheCommandLine) {
  const fs::path conf = write_conf("bad", "watch = true\nbaud = 1234\n");
  DaemonOptions o;
  testing::internal::CaptureStderr();
  EXPECT_EQ(parse({"--config", conf.string()}, o), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("baud"), std::string::npos) << err;
  fs::remove(conf);
}

TEST(AhrsdConfig, UnknownKeyAndMissingFileAreUsageErrors) {
  const fs::path conf = write_conf("extra", "watch = true\nbaud-rate = 9600\n");
  DaemonOptions o;
  testing::internal::CaptureStderr();
  EXPECT_EQ(parse({"--config", conf.string()}, o), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("baud-rate"), std::string::npos) << err;
  fs::remove(conf);
  DaemonOptions q;
  testing::internal::CaptureStderr();
  EXPECT_EQ(parse({"--config", "/nonexistent/ahrsd.conf", "--watch"}, q), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("/nonexistent/ahrsd.conf"),
            std::string::npos);
}

TEST(AhrsdConfig, ShippedFileParses) {
  DaemonOptions o;
  ASSERT_EQ(parse({"--config", AHRS_SOURCE_DIR "/packaging/ahrsd.conf", "--watch"}, o), -1);
  EXPECT_TRUE(o.ports.empty());
  EXPECT_EQ(o.baud, 115200u);
}

}  // namespace
