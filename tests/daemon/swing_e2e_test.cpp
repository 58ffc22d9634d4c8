// ahrsctl swing end to end: the real ahrs-emu (its turntable and its NMEA reference compass),
// ahrsd and ahrsctl. The emulator runs at x20 and the swings settle for 1 s of device time, so a
// swing of eight headings takes a few seconds of wall time.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "harness.hpp"

namespace daemon_test {
namespace {

EmuOptions swing_emu(std::string serial, std::vector<std::string> extra = {}) {
  EmuOptions o;
  o.serial = std::move(serial);
  o.speed = 20;
  o.extra = std::move(extra);
  return o;
}

std::vector<std::string> swing_args(std::vector<std::string> more = {}) {
  std::vector<std::string> a{"--json", "swing", "--settle", "1"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// ahrsctl with stdin, stdout and stderr on a pseudo-terminal, as a technician at a terminal
// runs it: isatty() is true, the prompts (stderr) and the table (stdout) both reach the screen.
// The child is a session leader (the pty is its controlling terminal) and so its own process
// group, killed by the destructor; PR_SET_PDEATHSIG covers a crashing test.
class PtyCtl {
 public:
  PtyCtl(const std::string& socket, const std::vector<std::string>& args) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
      throw HarnessError("cannot open a pseudo-terminal");
    const std::string slave = ::ptsname(master_);
    std::vector<std::string> argv{AHRSCTL_BIN, "--socket", socket};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargs;
    for (auto& a : argv) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) throw HarnessError("fork failed");
    if (pid_ == 0) {
      ::setsid();
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      const int fd = ::open(slave.c_str(), O_RDWR);  // a session leader's first tty: its terminal
      if (fd < 0) ::_exit(126);
      ::dup2(fd, 0);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      if (fd > 2) ::close(fd);
      ::execv(cargs[0], cargs.data());
      ::_exit(127);
    }
  }
  ~PtyCtl() {
    if (!reaped_) {
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::close(master_);
  }
  PtyCtl(const PtyCtl&) = delete;
  PtyCtl& operator=(const PtyCtl&) = delete;

  // Reads until `text` appears after the previous match; what came up to the end of it.
  // Throws after timeout_s, or if ahrsctl closed the terminal first, with what it printed.
  std::string read_until(const std::string& text, double timeout_s) {
    const auto t0 = Clock::now();
    for (;;) {
      const size_t at = seen_.find(text, pos_);
      if (at != std::string::npos) {
        std::string got = seen_.substr(pos_, at + text.size() - pos_);
        pos_ = at + text.size();
        return got;
      }
      const double left = timeout_s - seconds_since(t0);
      if (read_some(left) <= 0)
        throw HarnessError("ahrsctl printed no '" + text + "'; the terminal showed: " + seen_.substr(pos_));
    }
  }
  // What the terminal shows within the next `seconds` (the deadline is the test's, not ahrsctl's).
  std::string read_for(double seconds) {
    const auto t0 = Clock::now();
    const size_t from = seen_.size();
    for (double left = seconds; left > 0; left = seconds - seconds_since(t0))
      if (read_some(left) < 0) break;
    return seen_.substr(from);
  }
  void type(const std::string& keys) {
    if (::write(master_, keys.data(), keys.size()) != static_cast<ssize_t>(keys.size()))
      throw HarnessError("cannot type on the pseudo-terminal");
  }
  // Reads until ahrsctl closes the terminal, then its exit code (or -signal).
  int finish(double timeout_s) {
    const auto t0 = Clock::now();
    while (read_some(timeout_s - seconds_since(t0)) >= 0)
      if (seconds_since(t0) > timeout_s)
        throw HarnessError("ahrsctl still running after " + std::to_string(timeout_s) + " s; the terminal showed: " + seen_);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }
  const std::string& screen() const { return seen_; }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }
  // 1: read something; 0: nothing within timeout_s; -1: every slave fd is closed (EIO on Linux).
  int read_some(double timeout_s) {
    if (timeout_s <= 0) return 0;
    pollfd p{master_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000) + 1) <= 0) return 0;
    char b[4096];
    const ssize_t n = ::read(master_, b, sizeof b);
    if (n <= 0) return -1;
    seen_.append(b, static_cast<size_t>(n));
    return 1;
  }

  int master_ = -1;
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::string seen_;
  size_t pos_ = 0;
};

json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

// The paper's eight headings, in its order, each row consistent: error = reference - AHRS.
void expect_rows_consistent(const json& s) {
  const double table[8] = {350, 35, 80, 125, 170, 215, 260, 305};
  ASSERT_EQ(s["rows"].size(), 8u) << s.dump();
  double sum2 = 0;
  for (size_t i = 0; i < 8; ++i) {
    const json& r = s["rows"][i];
    EXPECT_EQ(r["target"].get<double>(), table[i]);
    double e = r["reference"].get<double>() - r["heading"].get<double>();
    e -= 360.0 * std::ceil((e - 180.0) / 360.0);
    EXPECT_NEAR(r["error"].get<double>(), e, 1e-9) << i;
    sum2 += e * e;
  }
  EXPECT_NEAR(s["rms"].get<double>(), std::sqrt(sum2 / 8), 1e-9);
}

TEST(SwingE2E, UncalibratedRouvFailsAndPassesAfterOnDeviceCalibration) {
  TempDir dir("swing-cal");
  Emulator emu(dir, "board", swing_emu("EMU-SW1"));
  Daemon d(dir, {emu.link()});
  // (a) The rouv board's hard iron is ~2.7 times the earth's field: the heading hardly turns.
  const CtlResult before = d.ctl(swing_args({"--average", "20"}));
  EXPECT_EQ(before.code, 1) << before.err;
  EXPECT_NE(before.err.find("swing: FAIL"), std::string::npos) << before.err;
  const json b = before.doc();
  expect_rows_consistent(b);
  EXPECT_FALSE(b["pass"].get<bool>());
  EXPECT_FALSE(b["calibrated"].get<bool>());
  EXPECT_GT(b["rms"].get<double>(), 10.0);
  EXPECT_TRUE(b["calibration_run"].is_null());
  // Progress per row on stderr.
  EXPECT_NE(before.err.find("swing 8/8: reference 305.0"), std::string::npos) << before.err;

  // (b) On-device calibration, a reduced GA (the turntable went back to the manoeuvre).
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", "7", "--samples",
                               "2000", "--generations", "800"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const std::string cal_run = cal.doc()["run_id"];
  const std::string out = dir / "out";
  const CtlResult after = d.ctl(swing_args({"--out", out}));
  ASSERT_EQ(after.code, 0) << after.err << after.out;
  const json a = after.doc();
  expect_rows_consistent(a);
  // The default average leaves each row's mean well below the 0.2° RMS a swing is to show: one
  // reading scatters by some 2.5° here, so the mean of 100 would scatter by 0.25°.
  for (const auto& row : a["rows"])
    EXPECT_LT(row["spread"].get<double>() / std::sqrt(row["samples"].get<double>()), 0.1) << row;
  EXPECT_TRUE(a["pass"].get<bool>());
  EXPECT_TRUE(a["calibrated"].get<bool>());
  EXPECT_LT(a["rms"].get<double>(), 1.0);
  EXPECT_LT(a["max"].get<double>(), 3.0);
  EXPECT_EQ(a["limits"]["rms"], 1.0);
  EXPECT_EQ(a["limits"]["max"], 3.0);
  for (const char* k : {"A", "B", "C", "D", "E"}) EXPECT_TRUE(a["coefficients"][k].is_number()) << k;
  // Files in --out, whole; the record linked to the calibration and stored with it.
  EXPECT_EQ(read_json(out + "/swing.json")["rms"], a["rms"]);
  std::ifstream csv(out + "/swing.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "index,label,target_deg,reference_deg,heading_deg,error_deg,spread_deg,samples");
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 8);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_EQ(a["calibration_run"], cal_run);
  EXPECT_TRUE(fs::exists(cal.doc()["record"].get<std::string>() + "/swing-" +
                         a["run_id"].get<std::string>() + ".json"));
  EXPECT_EQ(read_json(a["record"].get<std::string>() + "/swing.json")["pass"], true);
  const json runs = d.ctl({"--json", "runs"}).doc()["runs"];
  ASSERT_GE(runs.size(), 3u);
  EXPECT_EQ(runs[0]["kind"], "swing");
  EXPECT_EQ(runs[0]["status"], "pass");
  EXPECT_EQ(runs[0]["linked_run"], cal_run);
  // The human table says PASS.
  const CtlResult human = d.ctl({"swing", "--settle", "1", "--average", "20", "--limits", "rms=5,max=10"});
  EXPECT_EQ(human.code, 0) << human.err;
  EXPECT_NE(human.out.find("PASS"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("reference"), std::string::npos) << human.out;
}

// A vehicle that cannot tumble (pitch and roll within ±30°). The magnitude-only fit is
// refused by the coverage gate and nothing is applied; with the accelerometer term the board's
// calibration passes the compass swing within 1° RMS.
TEST(SwingE2E, VehicleWithinThirtyDegreesPassesWithTheAccelerometerTerm) {
  TempDir dir("swing-vehicle");
  Emulator emu(dir, "board", swing_emu("EMU-SW9", {"--envelope", "30"}));
  Daemon d(dir, {emu.link()});
  const CtlResult refused = d.ctl({"--json", "calibrate", "--on-device", "--seed", "7",
                                   "--generations", "1500"});
  EXPECT_EQ(refused.code, 7) << refused.out;  // a quality gate refused it
  EXPECT_NE(refused.err.find("cover too little of the sphere"), std::string::npos) << refused.err;
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", "7",
                               "--generations", "1500", "--accelerometer", "64"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const CtlResult sw = d.ctl(swing_args({"--average", "50"}));
  ASSERT_EQ(sw.code, 0) << sw.err << sw.out;
  const json s = sw.doc();
  expect_rows_consistent(s);
  EXPECT_TRUE(s["calibrated"].get<bool>());
  EXPECT_TRUE(s["pass"].get<bool>());
  EXPECT_LT(s["rms"].get<double>(), 1.0);
}

TEST(SwingE2E, MountYawShowsAsTheIndexError) {
  TempDir dir("swing-yaw");
  Emulator emu(dir, "board", swing_emu("EMU-SW2", {"--mount-yaw", "2"}));
  Daemon d(dir, {emu.link()});
  // The default on-device method (the GA, then the board's refinement), 4096 samples.
  const CtlResult cal = d.ctl({"calibrate", "--on-device", "--seed", "7"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const CtlResult r = d.ctl(swing_args({"--average", "200"}));
  ASSERT_LE(r.code, 1) << r.err;
  const json s = r.doc();
  expect_rows_consistent(s);
  // The board reads mount + 2°: error = reference - AHRS = -2° at every heading (emu README).
  // 200 averaged headings of ~2.7° noise each leave ~0.2° per row, so ~0.07° on A, ~0.1° on
  // B..E; the calibration's residual adds the rest. Measured (bench/README, compass swing): over
  // 10 emulator seeds the largest |B..E| was 0.27° after the default method; after the paper's
  // GA alone it was 0.59° in 1 of 12 runs (C, the soft iron's residual), which 0.5° would fail.
  const json& c = s["coefficients"];
  EXPECT_NEAR(c["A"].get<double>(), -2.0, 0.4) << s.dump();
  for (const char* k : {"B", "C", "D", "E"}) EXPECT_LT(std::abs(c[k].get<double>()), 0.5) << k << s.dump();
  EXPECT_NEAR(s["mean"].get<double>(), -2.0, 0.4);
}

TEST(SwingE2E, NmeaReferenceCompass) {
  TempDir dir("swing-nmea");
  const std::string compass = dir / "compass";
  Emulator emu(dir, "board", swing_emu("EMU-SW3", {"--nmea-link", compass, "--nmea-sentence", "HDT",
                                                   "--declination", "5"}));
  Daemon d(dir, {emu.link()});
  // HDT is true heading: without a declination there is no magnetic reference.
  const CtlResult nodecl = d.ctl(swing_args({"--nmea", compass}));
  EXPECT_EQ(nodecl.code, 1);
  EXPECT_NE(nodecl.err.find("nmea " + compass), std::string::npos) << nodecl.err;
  EXPECT_NE(nodecl.err.find("HEHDT"), std::string::npos) << nodecl.err;
  EXPECT_NE(nodecl.err.find("declination"), std::string::npos) << nodecl.err;
  // With it: the compass on the turntable reads the commanded heading (true - 5°, to 0.1°).
  const CtlResult ok = d.ctl(swing_args({"--nmea", compass, "--declination", "5", "--average", "20"}));
  ASSERT_LE(ok.code, 1) << ok.err;
  const json s = ok.doc();
  expect_rows_consistent(s);
  EXPECT_EQ(s["reference_source"], "nmea");
  EXPECT_EQ(s["nmea"]["sentence"], "HEHDT");
  EXPECT_EQ(s["nmea"]["rejected"], 0);
  for (const auto& r : s["rows"]) {
    double e = r["reference"].get<double>() - r["target"].get<double>();
    e -= 360.0 * std::ceil((e - 180.0) / 360.0);
    EXPECT_LT(std::abs(e), 0.11) << r.dump();
    EXPECT_GT(r["nmea_sentences"].get<int>(), 0);
  }

  // Without the turntable: the daemon prompts, the client turns the board (here: 3° past the
  // target, by the turntable command) and continues; the live compass is the reference.
  RawSocket sock(d.socket());
  sock.send(R"({"id": 1, "cmd": "swing", "use_turntable": false, "interactive": true, "settle_s": 1,)"
            R"( "average": 20, "nmea": ")" + compass + R"(", "declination": 5,)"
            R"( "reference": [0, 72, 144, 216, 288]})" "\n");
  int prompts = 0;
  json reply;
  for (;;) {
    const json m = json::parse(sock.line(60));
    if (m["id"] == 2) {  // a swing_continue answered
      EXPECT_TRUE(m["ok"].get<bool>()) << m.dump();
      continue;
    }
    if (!m.contains("event")) {
      reply = m;
      break;
    }
    if (m["event"] != "swing_prompt") continue;
    ++prompts;
    EXPECT_EQ(m["wait_for"], "swing_continue");
    EXPECT_NE(m["message"].get<std::string>().find("then press Enter"), std::string::npos);
    const double to = std::fmod(m["target"].get<double>() + 3.0, 360.0);
    ASSERT_EQ(d.ctl({"turntable", "--heading", std::to_string(to)}).code, 0);
    sock.send(R"({"id": 2, "cmd": "swing_continue", "token": ")" + m["token"].get<std::string>() + "\"}\n");
  }
  ASSERT_TRUE(reply["ok"].get<bool>()) << reply.dump();
  EXPECT_EQ(prompts, 5);
  const json& rows = reply["result"]["rows"];
  ASSERT_EQ(rows.size(), 5u);
  for (const auto& r : rows) {
    double e = r["reference"].get<double>() - r["target"].get<double>() - 3.0;
    e -= 360.0 * std::ceil((e - 180.0) / 360.0);
    EXPECT_LT(std::abs(e), 0.11) << r.dump();
  }
  EXPECT_EQ(reply["result"]["moved_by"], "technician");
  // A continue with no swing waiting is refused, plainly.
  sock.send(R"({"id": 3, "cmd": "swing_continue"})" "\n");
  const json none = json::parse(sock.line(10));
  EXPECT_FALSE(none["ok"].get<bool>());
  EXPECT_NE(none["error"]["message"].get<std::string>().find("no swing is running"), std::string::npos);
}

// `swing --manual` on a terminal, as a technician runs it. The emulator has a turntable,
// so only --manual brings the prompts. The board is held still at 0° and never turned: every row
// reads about the same heading and the uncalibrated board fails.
TEST(SwingE2E, ManualSwingPromptsOnTheTerminal) {
  TempDir dir("swing-manual");
  Emulator emu(dir, "board", swing_emu("EMU-SW5"));
  Daemon d(dir, {emu.link()});
  // Else the emulator's calibration manoeuvre tumbles the board and it is never still.
  ASSERT_EQ(d.ctl({"turntable", "--heading", "0"}).code, 0);
  const std::string out = dir / "out";
  PtyCtl ctl(d.socket(), {"swing", "--manual", "--settle", "0.5", "--average", "10", "--out", out});
  // The prompt writes the heading as 035.0°, the row as 35.0°.
  const char* prompted[8] = {"350.0", "035.0", "080.0", "125.0", "170.0", "215.0", "260.0", "305.0"};
  const char* rows[8] = {"350.0", "35.0", "80.0", "125.0", "170.0", "215.0", "260.0", "305.0"};
  for (int i = 0; i < 8; ++i) {
    const std::string n = "swing " + std::to_string(i + 1) + "/8: ";
    const std::string prompt = n + "turn the board to " + prompted[i] + "°, then press Enter";
    const std::string got = ctl.read_until(prompt, 15);
    const std::string before = got.substr(0, got.size() - prompt.size());
    EXPECT_EQ(before.find("press Enter"), std::string::npos) << "another prompt before " << prompt << ": " << before;
    if (i == 0) {
      // It waits for the Enter: one entry takes ~30 ms of wall time at x20, so in 0.5 s an
      // ahrsctl that did not wait would have printed the next rows.
      const std::string idle = ctl.read_for(0.5);
      EXPECT_EQ(idle.find("swing 1/8: reference"), std::string::npos) << idle;
      EXPECT_EQ(idle.find("swing 2/8"), std::string::npos) << idle;
    }
    ctl.type("\n");
    ctl.read_until(n + "reference " + rows[i] + "°", 15);
  }
  EXPECT_EQ(ctl.finish(15), 1) << ctl.screen();
  const std::string screen = ctl.screen();
  EXPECT_EQ(screen.find("swing 9/"), std::string::npos) << screen;
  EXPECT_NE(screen.find("compass swing of EMU-SW5: 8 headings, reference table, moved by technician"
                        " (board not calibrated)"),
            std::string::npos)
      << screen;
  EXPECT_NE(screen.find("limits RMS 1°, max 3°: FAIL"), std::string::npos) << screen;
  EXPECT_NE(screen.find("swing: FAIL: RMS"), std::string::npos) << screen;

  // The printed table is the swing's result (swing.json in --out), row by row.
  const json s = read_json(out + "/swing.json");
  expect_rows_consistent(s);
  EXPECT_EQ(s["moved_by"], "technician");
  EXPECT_FALSE(s["pass"].get<bool>());
  EXPECT_GT(s["rms"].get<double>(), 10.0);
  const size_t head = screen.find("error °");
  ASSERT_NE(head, std::string::npos) << screen;
  std::istringstream lines(screen.substr(screen.find('\n', head) + 1));
  std::string line;
  for (size_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(std::getline(lines, line)) << screen;
    int index = 0;
    double ref = 0, ahrs = 0, err = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d %lf %lf %lf", &index, &ref, &ahrs, &err), 4) << line;
    const json& r = s["rows"][i];
    EXPECT_EQ(index, static_cast<int>(i) + 1);
    EXPECT_NEAR(ref, r["reference"].get<double>(), 0.05) << line;
    EXPECT_NEAR(ahrs, r["heading"].get<double>(), 0.05) << line;
    EXPECT_NEAR(err, r["error"].get<double>(), 0.005) << line;
    // Not turned: the heading of row 0 at every row. 10 averaged samples of the uncalibrated
    // board differ by ~0.1° row to row (measured, at most 0.23° in three runs); a turn is ≥ 45°.
    double dh = r["heading"].get<double>() - s["rows"][0]["heading"].get<double>();
    dh -= 360.0 * std::round(dh / 360.0);
    EXPECT_LT(std::abs(dh), 1.0) << line;
  }
}

TEST(SwingE2E, BadInputIsRefusedBeforeAnythingMoves) {
  TempDir dir("swing-bad");
  Emulator emu(dir, "board", swing_emu("EMU-SW4"));
  Daemon d(dir, {emu.link()});
  const std::string bad = dir / "bad.csv";
  std::ofstream(bad) << "reference_deg,label\n10,a\nnorth,b\n";
  const std::string out = dir / "out";
  const CtlResult r = d.ctl({"swing", "--reference", bad, "--out", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad + ":3: reference_deg 'north'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "no output for bad input";
  // Too few headings for the five deviation coefficients: refused by the daemon at once.
  const std::string few = dir / "few.csv";
  std::ofstream(few) << "reference_deg\n0\n90\n180\n";
  const CtlResult f = d.ctl({"swing", "--reference", few, "--out", out});
  EXPECT_EQ(f.code, 2);  // a parameter refused by the daemon: a usage error
  EXPECT_NE(f.err.find("swing: parameter reference"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(out));
  // No turntable, no compass and a client that cannot answer prompts: nobody can turn the board.
  RawSocket sock(d.socket());
  sock.send(R"({"id": 1, "cmd": "swing", "use_turntable": false, "interactive": false})" "\n");
  const json nobody = json::parse(sock.line(10));
  EXPECT_FALSE(nobody["ok"].get<bool>());
  EXPECT_NE(nobody["error"]["message"].get<std::string>().find("nobody can turn the board"), std::string::npos)
      << nobody.dump();
  // --manual without a terminal (stdin is /dev/null here) and without --nmea: the same.
  const CtlResult manual = d.ctl({"swing", "--manual"});
  EXPECT_EQ(manual.code, 1);
  EXPECT_NE(manual.err.find("nobody can turn the board"), std::string::npos) << manual.err;
  const CtlResult lim = d.ctl({"swing", "--limits", "rms=fast"});
  EXPECT_EQ(lim.code, 2);
  EXPECT_NE(lim.err.find("--limits"), std::string::npos) << lim.err;
  const CtlResult help = d.ctl({"swing", "--help"});
  EXPECT_EQ(help.code, 0);
  for (const char* opt : {"--reference", "--settle", "--average", "--limits", "--declination", "--nmea", "--out", "--manual"})
    EXPECT_NE(help.out.find(opt), std::string::npos) << opt;
}

}  // namespace
}  // namespace daemon_test
