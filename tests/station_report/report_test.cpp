// The batch report: every board has its row in report.html and report.csv, every plot exists
// and is a PNG, missing files are said so, and the page renders in headless Chromium with all
// its plots decoded.
#include "ahrs/station/report.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ahrs/station/result_json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace ahrs::station;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a shell command; its exit status, stdout in `out`.
int run(const std::string& cmd, std::string& out) {
  out.clear();
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A PNG's width and height from its IHDR chunk, or {0, 0} when it is not a PNG.
std::pair<int, int> png_size(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 ||
      bytes.compare(12, 4, "IHDR") != 0)
    return {0, 0};
  auto be32 = [&](size_t at) {
    int v = 0;
    for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

class ReportTest : public ::testing::Test {
 protected:
  // A batch of four boards: EMU-0001 passed with all its files (the real run's), EMU-0002
  // failed its swing (no swing.csv), EMU-0003 was never moved (no files), EMU-0004 has no
  // result.json at all.
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("station_report_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    const fs::path fx = STATION_REPORT_FIXTURE, boards = dir_ / "batch" / "boards";
    for (const char* s : {"EMU-0001", "EMU-0002", "EMU-0003", "EMU-0004"})
      fs::create_directories(boards / s);
    for (const char* f : {"dataset.csv", "calibration.json", "swing.csv"})
      fs::copy_file(fx / f, boards / "EMU-0001" / f);
    for (const char* f : {"dataset.csv", "calibration.json"})
      fs::copy_file(fx / f, boards / "EMU-0002" / f);
    const json ph = json::parse(read_file(fx / "calibration.json")).at("physical");
    StationResult pass;
    pass.batch_id = "B-TEST";
    pass.verdict = "PASS";
    pass.hard_iron_ut = ph.at("hard_iron_ut").get<std::array<double, 3>>();
    pass.field_ut = ph.at("field_ut").get<double>();
    pass.residual_rms_ut = ph.at("residual_rms_ut").get<double>();
    pass.residual_rms_percent = ph.at("residual_rms_percent").get<double>();
    pass.swing_rms_deg = 0.6049580098798807;  // the fixture run's swing.json
    pass.swing_max_deg = 0.9185428021935422;
    auto write = [&](StationResult r, const std::string& serial) {
      r.serial = serial;
      r.run_id = "B-TEST-" + serial;
      std::ofstream(boards / serial / "result.json") << result_to_json(r).dump(1);
    };
    write(pass, "EMU-0001");
    StationResult swing = pass;
    swing.verdict = "FAIL";
    swing.failed_step = "swing";
    swing.reason = "swing RMS 1.80 deg is over the profile's 1.00 deg";
    swing.swing_rms_deg = 1.8;
    swing.swing_max_deg = 3.1;
    write(swing, "EMU-0002");
    StationResult moved;
    moved.batch_id = pass.batch_id;
    moved.verdict = "FAIL";
    moved.failed_step = "collect";
    moved.reason = "the board was never moved";
    write(moved, "EMU-0003");
    const json batch = {
        {"batch_id", "B-TEST"},
        {"station", "bench-3"},
        {"profile",
         {{"name", "default"},
          {"version", "3"},
          {"sha256", std::string(64, 'c')},
          {"text", R"({"limits": {"residual_max_percent": 3.0}, "swing": {"rms_max_deg": 1.0}})"}}},
        {"started_utc", "2026-12-17T08:00:00.000Z"},
        {"finished_utc", "2026-12-17T08:20:00.000Z"}};
    std::ofstream(dir_ / "batch" / "batch.json") << batch.dump(1);
    out_ = dir_ / "out";
    write_report((dir_ / "batch").string(), out_.string());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static fs::path dir_, out_;
};
fs::path ReportTest::dir_, ReportTest::out_;

TEST_F(ReportTest, TheCsvHasEveryBoardWithItsVerdictAndFigures) {
  std::istringstream csv(read_file(out_ / "report.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(csv, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].rfind("serial,verdict,failed_step,reason,", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("EMU-0001,PASS,,,B-TEST-EMU-0001,", 0), 0u) << lines[1];
  EXPECT_EQ(
      lines[2].rfind("EMU-0002,FAIL,swing,swing RMS 1.80 deg is over the profile's 1.00 deg,", 0),
      0u);
  EXPECT_EQ(lines[3].rfind("EMU-0003,FAIL,collect,the board was never moved,", 0), 0u);
  EXPECT_EQ(lines[4].rfind("EMU-0004,NO RESULT,,", 0), 0u) << lines[4];
  EXPECT_NE(lines[4].find("EMU-0004/result.json: missing"), std::string::npos);
  // The figures as recorded, to the last digit.
  const json ph =
      json::parse(read_file(fs::path(STATION_REPORT_FIXTURE) / "calibration.json"))["physical"];
  const std::string residual = json(ph["residual_rms_ut"].get<double>()).dump();
  EXPECT_NE(lines[1].find("," + residual + ","), std::string::npos)
      << lines[1] << " / " << residual;
  EXPECT_NE(lines[1].find(",0.6049580098798807,0.9185428021935422,"), std::string::npos);
}

TEST_F(ReportTest, EveryPlotTheHtmlShowsIsAPngAndMissingFilesAreSaid) {
  const std::string html = read_file(out_ / "report.html");
  // Every <img src="S" alt="A"> as the script writes it (no <regex>: GCC 12 with ASan warns
  // inside it).
  std::vector<std::string> alts;
  const std::string src = "<img src=\"", alt = "\" alt=\"";
  for (size_t at = html.find(src); at != std::string::npos; at = html.find(src, at + 1)) {
    const size_t s0 = at + src.size(), s1 = html.find(alt, s0);
    ASSERT_NE(s1, std::string::npos);
    const size_t a0 = s1 + alt.size(), a1 = html.find('"', a0);
    const std::string file = html.substr(s0, s1 - s0);
    const auto [w, h] = png_size(read_file(out_ / file));
    EXPECT_GT(w, 100) << file;
    EXPECT_GT(h, 100) << file;
    alts.push_back(html.substr(a0, a1 - a0));
  }
  ASSERT_EQ(alts.size(), 4u + 2 * 4);  // yield, three distributions, two per board
  auto has = [&](const std::string& s) {
    return std::find(alts.begin(), alts.end(), s) != alts.end();
  };
  EXPECT_TRUE(has("EMU-0001 field cloud"));
  EXPECT_TRUE(has("EMU-0001 swing deviation"));
  EXPECT_TRUE(has("EMU-0002 swing deviation: swing.csv missing: no deviation curve"));
  EXPECT_TRUE(has("EMU-0003 field cloud: dataset.csv missing: no field cloud"));
  EXPECT_NE(html.find("1 of 4 boards passed"), std::string::npos);
}

TEST_F(ReportTest, ABatchFolderWithoutBatchJsonIsExit2NamingIt) {
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  std::string out;
  const std::string cmd = std::string(STATION_BIN) + " report " + empty.string() + " " +
                          (dir_ / "empty-out").string() + " 2>&1";
  EXPECT_EQ(run(cmd, out), 2);
  EXPECT_NE(out.find((empty / "batch.json").string() + ": missing"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "empty-out" / "report.html"));
}

TEST_F(ReportTest, TheStationsReportSubcommandWritesItIntoTheBatchFolder) {
  const fs::path batch = dir_ / "batch";
  fs::remove_all(batch / "report");
  std::string out;
  EXPECT_EQ(run(std::string(STATION_BIN) + " report " + batch.string() + " 2>&1", out), 0) << out;
  const std::string csv = read_file(batch / "report" / "report.csv");
  EXPECT_EQ(csv, read_file(out_ / "report.csv"));
  EXPECT_NE(csv.find("EMU-0004"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(batch / "report" / "report.html"));
}

TEST_F(ReportTest, RendersInHeadlessChromiumWithEveryPlot) {
  std::string out;
  if (run("command -v chromium", out) != 0)
    GTEST_SKIP() << "chromium is not installed (scripts/setup installs it)";
  const fs::path shot = dir_ / "shot.png", profile = dir_ / "chromium-profile";
  const std::string base =
      "timeout 180 chromium --headless --no-sandbox --disable-gpu --user-data-dir=" +
      profile.string() + " --window-size=1280,1800 ";
  const std::string url = "file://" + (out_ / "report.html").string();
  ASSERT_EQ(run(base + "--screenshot=" + shot.string() + " " + url + " 2>/dev/null", out), 0);
  EXPECT_EQ(png_size(read_file(shot)), (std::pair<int, int>{1280, 1800}));
  // Not blank: the pixels vary (a white page has a deviation of 0).
  ASSERT_EQ(
      run("/usr/bin/python3 -c \"import sys, matplotlib.image as m; a = m.imread(sys.argv[1]); "
          "print(float(a[..., :3].std()))\" " +
              shot.string(),
          out),
      0)
      << out;
  EXPECT_GT(std::stod(out), 0.05) << "the screenshot looks blank";
  ASSERT_EQ(run(base + "--dump-dom " + url + " 2>/dev/null", out), 0);
  // The page's own check, after load: every <img> complete with a decoded width.
  EXPECT_NE(out.find("data-images=\"12/12\""), std::string::npos) << out.substr(0, 2000);
  for (const char* row :
       {"<tr class=\"pass\" id=\"row-EMU-0001\"", "<tr class=\"fail\" id=\"row-EMU-0002\"",
        "<tr class=\"fail\" id=\"row-EMU-0003\"", "<tr class=\"missing\" id=\"row-EMU-0004\""})
    EXPECT_NE(out.find(row), std::string::npos) << row;
  fs::copy_file(shot, fs::path(AHRS_BINARY_DIR) / "station_report_screenshot.png",
                fs::copy_options::overwrite_existing);  // to look at
}

}  // namespace
