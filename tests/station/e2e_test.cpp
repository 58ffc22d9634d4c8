// A batch end to end: ahrs-station drives ahrsd over emulated boards on emulated fixtures
// (scripts/emu-fixture: ahrs-emu with --nv on a fixed --link, power-cycled by the station's
// --reset-cmd). One board computes a wrong result (--fault wrong-result) and must FAIL at
// verify; the others PASS; the results are in SQLite with their figures, the batch folder is
// complete, and history lists the runs.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "ahrs/station/store.hpp"
#include "harness.hpp"

namespace {

using namespace daemon_test;
const std::string kFixture = AHRS_SOURCE_DIR "/scripts/emu-fixture";
const std::string kProfile = AHRS_SOURCE_DIR "/daemon/station/profiles/emulator.json";

// The emulated fixtures of a test: powered off at the end, whatever happens.
class Fixtures {
 public:
  explicit Fixtures(const TempDir& dir) : dir_(dir / "fix") {}
  ~Fixtures() { (void)sh("stop"); }
  std::string port(const std::string& serial) const { return dir_ + "/" + serial; }
  void start(const std::string& serial, const std::string& options) {
    if (sh("start " + serial + " " + options) != 0) throw HarnessError("emu-fixture start " + serial + " failed");
  }
  // The station's --reset-cmd for these fixtures.
  std::string reset_cmd() const {
    return "AHRS_EMU=" + std::string(AHRS_EMU_BIN) + " " + kFixture + " " + dir_ + " reset \"$1\"";
  }

 private:
  int sh(const std::string& args) const {
    return std::system(("AHRS_EMU=" + std::string(AHRS_EMU_BIN) + " " + kFixture + " " + dir_ + " " + args).c_str());
  }
  std::string dir_;
};

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

std::map<std::string, json> verdicts(const std::vector<json>& events) {
  std::map<std::string, json> v;
  for (const auto& e : events)
    if (e.value("event", "") == "verdict") v[e["board"]] = e;
  return v;
}

std::unique_ptr<Process> station(const TempDir& dir, const Daemon& d, std::vector<std::string> args,
                                 const std::string& tag) {
  std::vector<std::string> argv{AHRS_STATION_BIN, "--socket", d.socket(), "--data-dir", dir / "station"};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<Process>(argv, dir / (tag + ".out"), dir / (tag + ".err"));
}

TEST(StationE2E, ABatchPassesItsGoodBoardsAndFailsTheWrongResultAtVerify) {
  TempDir dir("station");
  Fixtures fix(dir);
  const std::vector<std::string> serials{"ST-A1", "ST-A2", "ST-BAD"};
  fix.start("ST-A1", "--speed 25 --seed 11");
  fix.start("ST-A2", "--speed 25 --seed 12");
  fix.start("ST-BAD", "--speed 25 --seed 13 --fault wrong-result");
  Daemon d(dir, {fix.port("ST-A1"), fix.port("ST-A2"), fix.port("ST-BAD")});

  std::ofstream(dir / "scans.txt") << "ST-A1 LABEL 0001\n";  // the operator scanned one label
  auto p = station(dir, d, {"--json", "run", "--profile", kProfile, "--station", "e2e",
                            "--reset-cmd", fix.reset_cmd(), "--scan", dir / "scans.txt"}, "run");
  const int code = p->wait(900);
  const std::string out = read_file(p->out_path()), err = read_file(p->err_path());
  ASSERT_EQ(code, 1) << out << err;  // one board FAILED
  const auto events = json_lines(out);
  const auto v = verdicts(events);
  ASSERT_EQ(v.size(), 3u) << out;
  EXPECT_EQ(v.at("ST-A1")["verdict"], "PASS") << v.at("ST-A1").dump();
  EXPECT_EQ(v.at("ST-A2")["verdict"], "PASS") << v.at("ST-A2").dump();
  EXPECT_EQ(v.at("ST-BAD")["verdict"], "FAIL");
  EXPECT_EQ(v.at("ST-BAD")["failed_step"], "verify");
  EXPECT_NE(v.at("ST-BAD")["reason"].get<std::string>().find("DIFFERENT"), std::string::npos);
  EXPECT_EQ(events.front()["event"], "batch_started");
  ASSERT_EQ(events.back()["event"], "batch_finished");
  const std::string batch_id = events.back()["batch_id"], batch_dir = events.back()["batch_dir"];

  // The store: every run with its figures, the profile's text and hash.
  auto store = ahrs::station::open_store(dir / "station/station.sqlite");
  const auto rows = store->batch(batch_id);
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.station, "e2e");
    EXPECT_EQ(r.profile_version, "1.0.0");
    EXPECT_EQ(r.profile_text, read_file(kProfile));
    EXPECT_EQ(r.profile_sha256.size(), 64u);
    EXPECT_FALSE(r.cal_run_id.empty());
    EXPECT_EQ(r.operator_scan, r.serial == "ST-A1" ? "LABEL 0001" : "") << r.serial;
    ASSERT_TRUE(r.hard_iron_ut && r.soft_iron && r.residual_rms_percent && r.field_ut) << r.serial;
    EXPECT_NEAR((*r.hard_iron_ut)[0], -125, 10) << r.serial;  // the rouv board's truth
    if (r.verdict == "PASS") {
      ASSERT_TRUE(r.swing_rms_deg && r.swing_max_deg) << r.serial;
      EXPECT_LE(*r.swing_rms_deg, 1.0);
      const json times = json::parse(r.step_times_json);
      for (const char* s : {"identify", "collect", "calibrate", "verify", "limits", "store", "readback", "swing"})
        EXPECT_TRUE(times.contains(s)) << r.serial << " " << s << " " << r.step_times_json;
    } else {
      EXPECT_FALSE(r.swing_rms_deg);
    }
  }

  // The batch folder the report reads.
  const json batch = json::parse(read_file(batch_dir + "/batch.json"));
  EXPECT_EQ(batch["batch_id"], batch_id);
  EXPECT_EQ(batch["counts"]["boards"], 3);
  EXPECT_EQ(batch["counts"]["pass"], 2);
  EXPECT_EQ(batch["profile"]["sha256"], rows[0].profile_sha256);
  for (const auto& s : serials) {
    const std::string b = batch_dir + "/boards/" + s + "/";
    EXPECT_EQ(json::parse(read_file(b + "result.json"))["serial"], s);
    EXPECT_NE(read_file(b + "dataset.csv").find("# mag: counts of"), std::string::npos) << s;
    EXPECT_TRUE(json::parse(read_file(b + "calibration.json")).contains("physical")) << s;
    EXPECT_EQ(fs::exists(b + "swing.csv"), s != "ST-BAD") << s;
  }
  EXPECT_NE(read_file(batch_dir + "/boards/ST-A1/swing.csv").find("index,label,target_deg"), std::string::npos);
  // The profile's swing.average reached the daemon: its swing record (swing.json in the swing's
  // run, and a copy beside the calibration's when it is known) says what was averaged.
  std::set<std::string> swings;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(d.data_dir()) / "boards" / "ST-A1")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("swing", 0) != 0 || e.path().extension() != ".json") continue;
    const json swing = json::parse(read_file(e.path().string()));
    EXPECT_EQ(swing["average"], 100) << e.path();
    swings.insert(swing.value("run_id", ""));
  }
  EXPECT_EQ(swings.size(), 1u);

  // The DIFFERENT result never reached the board's memory; the good ones survived their reset.
  EXPECT_NE(d.ctl({"--json", "--board", "ST-BAD", "calibration"}).doc()["state"], "stored");
  EXPECT_EQ(d.ctl({"--json", "--board", "ST-A1", "calibration"}).doc()["state"], "stored");

  // history: the unit's runs from the store.
  auto h = station(dir, d, {"--json", "history", "ST-BAD"}, "history");
  ASSERT_EQ(h->wait(60), 0) << read_file(h->err_path());
  const json hist = json::parse(read_file(h->out_path()));
  ASSERT_EQ(hist["runs"].size(), 1u);
  EXPECT_EQ(hist["runs"][0]["verdict"], "FAIL");
  EXPECT_EQ(hist["runs"][0]["failed_step"], "verify");
}

TEST(StationE2E, CtrlCCancelsTheRunInFlightAndRecordsItInterrupted) {
  TempDir dir("stint");
  Fixtures fix(dir);
  fix.start("ST-C1", "--speed 2");  // slow: the collection is still running at the Ctrl-C
  Daemon d(dir, {fix.port("ST-C1")});
  auto p = station(dir, d, {"--json", "run", "--profile", kProfile}, "run");
  const auto t0 = std::chrono::steady_clock::now();
  while (read_file(p->out_path()).find("\"progress\"") == std::string::npos) {
    ASSERT_TRUE(p->running()) << read_file(p->err_path());
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(120));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  p->signal(SIGINT);
  ASSERT_EQ(p->wait(120), 130) << read_file(p->err_path());
  const auto v = verdicts(json_lines(read_file(p->out_path())));
  ASSERT_EQ(v.count("ST-C1"), 1u);
  EXPECT_EQ(v.at("ST-C1")["verdict"], "FAIL");
  EXPECT_EQ(v.at("ST-C1")["reason"], "interrupted");
  EXPECT_EQ(v.at("ST-C1")["failed_step"], "collect");
  auto store = ahrs::station::open_store(dir / "station/station.sqlite");
  const auto runs = store->history("ST-C1");
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].reason, "interrupted");
  // The daemon cancelled the board's run too (its record ends a moment later).
  json r;
  for (int i = 0; i < 300; ++i) {
    r = d.ctl({"--json", "runs"}).doc();
    if (!r["runs"].empty() && r["runs"][0]["status"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(r["runs"].empty());
  EXPECT_EQ(r["runs"][0]["status"], "cancelled") << r.dump();
}

// A board still busy with another client's run (a station killed mid-batch and restarted
// while ahrsd cancels the old run, a technician's calibrate) is waited for: the station's own
// collection starts once the other run has ended, instead of a FAIL at collect (board_busy).
TEST(StationE2E, ABoardBusyWithAnotherRunIsWaitedForNotFailed) {
  TempDir dir("stbusy");
  Fixtures fix(dir);
  fix.start("ST-B1", "--speed 2");
  Daemon d(dir, {fix.port("ST-B1")});
  auto other = d.ctl_async({"calibrate", "--on-device", "--seed", "3"}, "other");
  const auto busy = [&] {
    const json b = d.ctl({"--json", "boards"}).doc();
    return !b["boards"].empty() && b["boards"][0]["busy"].is_string();
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (!busy()) {
    ASSERT_TRUE(other->running()) << read_file(other->err_path());
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  auto p = station(dir, d, {"--json", "run", "--profile", kProfile}, "run");
  const auto seen = [&](const std::string& what) {
    const auto t1 = std::chrono::steady_clock::now();
    while (read_file(p->out_path()).find(what) == std::string::npos) {
      if (!p->running() || std::chrono::steady_clock::now() - t1 > std::chrono::seconds(120)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return true;
  };
  ASSERT_TRUE(seen("waiting for the board's on-device calibration to end"))
      << read_file(p->out_path()) << read_file(p->err_path());
  other->signal(SIGINT);  // its client gone, ahrsd cancels the run
  other->wait(60);
  ASSERT_TRUE(seen("coverage ")) << read_file(p->out_path()) << read_file(p->err_path());
  EXPECT_EQ(read_file(p->out_path()).find("\"verdict\""), std::string::npos) << read_file(p->out_path());
  p->signal(SIGINT);
  EXPECT_EQ(p->wait(120), 130) << read_file(p->err_path());
}

TEST(StationE2E, WatchTestsABoardPluggedInAfterTheStart) {
  TempDir dir("stwatch");
  Fixtures fix(dir);
  // The daemon knows the fixture's port; no board is on it yet (closed, reopened every second).
  Daemon d(dir, {}, {"--port", fix.port("ST-W1")});
  auto p = station(dir, d, {"--json", "run", "--profile", kProfile, "--watch", "--count", "1"}, "run");
  const auto t0 = std::chrono::steady_clock::now();
  while (read_file(p->out_path()).find("batch_started") == std::string::npos) {
    ASSERT_TRUE(p->running()) << read_file(p->err_path());
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  EXPECT_TRUE(p->running());  // waiting for a board, not ended for want of one
  fix.start("ST-W1", "--speed 25");
  ASSERT_EQ(p->wait(300), 0) << read_file(p->out_path()) << read_file(p->err_path());
  const auto v = verdicts(json_lines(read_file(p->out_path())));
  ASSERT_EQ(v.count("ST-W1"), 1u);
  EXPECT_EQ(v.at("ST-W1")["verdict"], "PASS");
}

// A fixture with a reference compass (the emulator's NMEA 0183 output on its own pty): the swing
// is measured against what the compass reads, and a malformed --nmea is refused before anything.
TEST(StationE2E, AFixtureWithAReferenceCompassSwingsAgainstIt) {
  TempDir dir("stnmea");
  Fixtures fix(dir);
  const std::string compass = dir / "compass";
  fix.start("ST-N1", "--speed 25 --nmea-link " + compass);
  Daemon d(dir, {fix.port("ST-N1")});
  auto bad = station(dir, d, {"run", "--profile", kProfile, "--nmea", "ST-N1"}, "bad");
  EXPECT_EQ(bad->wait(60), 2);
  EXPECT_NE(read_file(bad->err_path()).find("expected SERIAL=PORT"), std::string::npos)
      << read_file(bad->err_path());
  auto p = station(dir, d, {"--json", "run", "--profile", kProfile, "--board", "ST-N1", "--nmea",
                            "ST-N1=" + compass},
                   "run");
  ASSERT_EQ(p->wait(300), 0) << read_file(p->out_path()) << read_file(p->err_path());
  const auto v = verdicts(json_lines(read_file(p->out_path())));
  ASSERT_EQ(v.count("ST-N1"), 1u);
  EXPECT_EQ(v.at("ST-N1")["verdict"], "PASS") << v.at("ST-N1");
  // The daemon's swing record says where its reference came from.
  const json runs = d.ctl({"--json", "runs"}).doc()["runs"];
  int swings = 0;
  for (const json& r : runs) {
    if (r["kind"] != "swing") continue;
    ++swings;
    const json s = json::parse(read_file(r["dir"].get<std::string>() + "/swing.json"));
    EXPECT_EQ(s["reference_source"], "nmea") << s;
    EXPECT_GT(s["nmea"]["accepted"].get<int>(), 0) << s;
  }
  EXPECT_EQ(swings, 1) << runs;
}

TEST(StationE2E, ABadProfileIsOneLineNamingTheFileAndField) {
  TempDir dir("stbad");
  std::ofstream(dir / "p.json") << R"({"format": 1, "name": "x", "version": "1", "firmware": "0.1.0",
    "limits": {"hard_iron_max_ut": "lots"}})";
  Process p({AHRS_STATION_BIN, "--socket", dir / "none.sock", "--data-dir", dir / "st", "run", "--profile",
             dir / "p.json"}, dir / "o", dir / "e");
  EXPECT_EQ(p.wait(60), 2);
  EXPECT_EQ(read_file(dir / "e"),
            "ahrs-station: " + (dir / "p.json") + ": limits.hard_iron_max_ut: must be a number\n");
}

}  // namespace
