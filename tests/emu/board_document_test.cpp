// ahrs-emu against what PROTOCOL.md says and what the technician reads: the info example is what
// `ahrs-emu --preset rouv` answers; cal_progress comes at least every 250 ms of device time on
// the emulator too (whose loop turns are bounded in device time); the coverage a board held still
// reports is the coverage gate's own figure and never ends collection early; and every program
// prints the one project version, which the board's info reports.
#include <signal.h>
#include <stdio.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "ahrs/version.hpp"
#include "e2e_support.hpp"
#include "emu_client.hpp"

using namespace emu_test;

namespace {

// The "key: value" lines of the first ahrs-example block of PROTOCOL.md for `message`, comments
// after '#' dropped (strings keep their quotes).
std::map<std::string, std::string> document_example(const std::string& message, const std::string& kind) {
  std::ifstream in(std::string(AHRS_SOURCE_DIR) + "/protocol/PROTOCOL.md");
  EXPECT_TRUE(in.good());
  std::map<std::string, std::string> block;
  bool inside = false;
  for (std::string l; std::getline(in, l);) {
    if (l == "```ahrs-example") {
      inside = true;
      block.clear();
      continue;
    }
    if (!inside) continue;
    if (l == "```" || l == "frame:") {  // the frame's hex lines follow: not fields
      if (block["message"] == message && block["kind"] == kind) return block;
      inside = false;
      continue;
    }
    const size_t colon = l.find(": ");
    if (colon == std::string::npos) continue;
    std::string v = l.substr(colon + 2);
    if (v.empty() || v[0] != '"') v = v.substr(0, v.find('#'));
    while (!v.empty() && v.back() == ' ') v.pop_back();
    block[l.substr(0, colon)] = v;
  }
  ADD_FAILURE() << "PROTOCOL.md has no " << kind << " example of " << message;
  return {};
}

float as_float(const std::string& s) { return std::strtof(s.c_str(), nullptr); }
unsigned long as_uint(const std::string& s) { return std::strtoul(s.c_str(), nullptr, 0); }
std::string quoted(const char* s) {
  std::string q = "\"";
  q += s;
  q += '"';
  return q;
}

// Runs a program and returns what it printed on stdout; exit_code gets its exit status.
std::string run_program(const std::string& command, int& exit_code) {
  FILE* p = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (p == nullptr) {
    exit_code = -1;
    return "";
  }
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int st = ::pclose(p);
  exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

// Every cal_progress event of a run until its cal_result (wall-time deadline).
bool follow_run(Client& c, std::vector<proto::CalProgress>& progress, proto::CalResult& result,
                double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    Received r;
    if (!c.next_event(r, 1.0)) continue;
    const proto::Frame f = r.frame();
    proto::CalProgress p;
    if (proto::frame_is<proto::CalProgress>(f.header) && proto::decode_message(f, p) == proto::Status::ok)
      progress.push_back(p);
    if (proto::frame_is<proto::CalResult>(f.header) && proto::decode_message(f, result) == proto::Status::ok)
      return true;
  }
  return false;
}

}  // namespace

TEST(EmuDocument, InfoExampleIsWhatEmuRouvReports) {
  const auto doc = document_example("info", "reply");
  ASSERT_FALSE(doc.empty());
  TempDir dir("doc-info");
  EmuProcess emu({"--link", dir / "board", "--preset", "rouv", "--speed", "5"});
  Client c(dir / "board");
  const proto::Info info = c.hello();
  // Everything but boot_id (random at each reset) and the calibration state and slots (the
  // example's board has stored twice).
  EXPECT_EQ(as_uint(doc.at("protocol_version")), info.protocol_version);
  EXPECT_EQ(as_uint(doc.at("firmware_major")), info.firmware_major);
  EXPECT_EQ(as_uint(doc.at("firmware_minor")), info.firmware_minor);
  EXPECT_EQ(as_uint(doc.at("firmware_patch")), info.firmware_patch);
  EXPECT_EQ(as_uint(doc.at("capabilities")), info.capabilities);
  EXPECT_EQ(as_float(doc.at("mag_scale")), info.mag_scale);
  EXPECT_EQ(as_float(doc.at("acc_scale")), info.acc_scale);
  EXPECT_EQ(as_float(doc.at("gyro_scale")), info.gyro_scale);
  EXPECT_EQ(as_float(doc.at("mag_full_scale")), info.mag_full_scale);
  EXPECT_EQ(as_float(doc.at("acc_full_scale")), info.acc_full_scale);
  EXPECT_EQ(as_float(doc.at("gyro_full_scale")), info.gyro_full_scale);
  EXPECT_EQ(as_uint(doc.at("sample_rate_hz")), info.sample_rate_hz);
  EXPECT_EQ(as_uint(doc.at("max_sample_rate_hz")), info.max_sample_rate_hz);
  EXPECT_EQ(as_uint(doc.at("dataset_capacity")), info.dataset_capacity);
  EXPECT_EQ(doc.at("serial"), quoted(info.serial));
  EXPECT_EQ(doc.at("sensor_model"), quoted(info.sensor_model));
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuDocument, ProgressComesAtLeastEvery250msOfDeviceTime) {
  TempDir dir("doc-progress");
  EmuProcess emu({"--link", dir / "board", "--preset", "rouv", "--speed", "20"});
  Client c(dir / "board");
  c.hello();
  const uint32_t id = c.command(cal_start(1024, 3000, 4));
  std::vector<proto::CalProgress> seen;
  proto::CalResult result;
  ASSERT_TRUE(follow_run(c, seen, result, 300.0)) << "no cal_result";
  EXPECT_EQ(result.dataset_id, id);
  // Every progress event is there (no event seq gap), so the gaps are the board's.
  EXPECT_EQ(c.stats().event_gaps, 0u);
  ASSERT_GT(seen.size(), 20u);
  uint64_t worst = 0;
  for (size_t i = 1; i < seen.size(); ++i)
    worst = std::max(worst, seen[i].elapsed_us - seen[i - 1].elapsed_us);
  EXPECT_LE(worst, 250000u) << "longest gap between two cal_progress, device time";
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuDocument, ABoardHeldStillNeverStopsOnCoverageAndShowsTheGatesFigure) {
  TempDir dir("doc-still");
  EmuProcess emu({"--link", dir / "board", "--preset", "rouv", "--speed", "20"});
  Client c(dir / "board");
  c.hello();
  // Held at heading 90 and given time to get there and settle.
  proto::Turntable t;
  t.mode = proto::TurntableMode::hold;
  t.heading_deg = 90;
  c.command(t);
  proto::PingReply p0, p1;
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::Ping{}, p0, n));
  do {
    c.pump(0.2);
    ASSERT_TRUE(c.call(proto::Ping{}, p1, n));
  } while (p1.device_time_us < p0.device_time_us + 15000000);
  c.clear_events();
  proto::CalStart s = cal_start(1024, 300, 6);
  s.coverage_target = 0.8f;
  const uint32_t id = c.command(s);
  std::vector<proto::CalProgress> seen, collecting, fitting;
  proto::CalResult result;
  ASSERT_TRUE(follow_run(c, seen, result, 300.0)) << "no cal_result";
  for (const auto& p : seen)
    (p.phase == proto::CalPhase::collecting ? collecting : fitting).push_back(p);
  ASSERT_EQ(result.dataset_id, id);
  // Collection ran to the full dataset: the target was never met by a passing gate.
  EXPECT_EQ(result.dataset_count, 1024);
  EXPECT_NE(result.status, proto::ErrorCode::ok) << "a board held still was calibrated";
  ASSERT_FALSE(collecting.empty());
  ASSERT_FALSE(fitting.empty());
  for (const auto& p : collecting) EXPECT_LT(p.coverage, 0.8f) << "at " << p.samples_collected << " samples";
  // The figure shown once the dataset is complete is the one the gate reports with the result.
  EXPECT_EQ(fitting.front().coverage, result.coverage);
  std::printf("held still: live coverage %.4f at the end of collection, gate %.4f, status %s\n",
              fitting.front().coverage, result.coverage, proto::error_code_text(result.status));
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuDocument, EveryProgramPrintsTheProjectVersionWhichTheBoardReports) {
  const std::string bin = AHRS_BINARY_DIR;
  const std::map<std::string, std::string> programs = {
      {"ahrs-emu", bin + "/firmware/ports/emu/ahrs-emu"},
      {"ahrsd", bin + "/daemon/ahrsd/ahrsd"},
      {"ahrsctl", bin + "/daemon/ahrsctl/ahrsctl"},
      {"magcal", bin + "/daemon/magcal/magcal"},
  };
  for (const auto& [name, path] : programs) {
    SCOPED_TRACE(name);
    int code = -1;
    const std::string out = run_program(path + " --version", code);
    EXPECT_EQ(code, 0);
    EXPECT_EQ(out, name + " " + AHRS_VERSION + "\n");
  }
  TempDir dir("doc-version");
  EmuProcess emu({"--link", dir / "board", "--speed", "5"});
  Client c(dir / "board");
  const proto::Info info = c.hello();
  const std::string board = std::to_string(info.firmware_major) + "." +
                            std::to_string(info.firmware_minor) + "." +
                            std::to_string(info.firmware_patch);
  EXPECT_EQ(board, AHRS_VERSION);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}
