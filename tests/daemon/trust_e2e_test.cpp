// The bench technician's flow through ahrsd and ahrsctl on ahrs-emu, held to what it says: only
// a verified run reaches the board's memory, verify checks the run the board applies, Ctrl-C and
// a client gone cancel the board's run, every failed run ends with a status and a reason, and
// failures come with distinct exit codes and one JSON error object.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "harness.hpp"

namespace daemon_test {
namespace {

const std::vector<std::string> kSmallRun = {"--samples", "1000", "--generations", "300"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

EmuOptions opts(std::string serial, double speed = 10, std::string fault = "",
                std::vector<std::string> extra = {}) {
  EmuOptions o;
  o.serial = std::move(serial);
  o.speed = speed;
  o.fault = std::move(fault);
  o.extra = std::move(extra);
  return o;
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// The newest run of the board, polled until `pred` holds (or the deadline: the last one seen).
json wait_run(const Daemon& d, const std::function<bool(const json&)>& pred, double timeout_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  json last;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    const CtlResult r = d.ctl({"--json", "runs"});
    if (r.code == 0 && !r.doc()["runs"].empty()) {
      last = r.doc()["runs"][0];
      if (pred(last)) return last;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return last;
}

// Waits until a file's text contains `what` (a progress line of ahrsctl, say).
bool wait_text(const std::string& path, const std::string& what, double timeout_s = 60) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < timeout_s) {
    if (contains(read_file(path), what)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(TrustE2E, AWrongResultIsNeverStoredUnlessForcedWithAReason) {
  TempDir dir("trust-wrong");
  Emulator emu(dir, "board", opts("EMU-TW", 10, "wrong-result"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl(cat({"--json", "calibrate", "--on-device", "--seed", "5"}, kSmallRun));
  ASSERT_EQ(cal.code, 0) << cal.err;
  const std::string rec = cal.doc()["record"];
  // Not verified yet: refused, with the reason and the exit code of an unverified result.
  const CtlResult early = d.ctl({"store"});
  EXPECT_EQ(early.code, 8) << early.err;
  EXPECT_TRUE(contains(early.err, "store refused")) << early.err;
  EXPECT_TRUE(contains(early.err, "was not verified")) << early.err;
  const CtlResult ver = d.ctl({"verify"});
  EXPECT_EQ(ver.code, 8) << ver.err;
  EXPECT_TRUE(contains(ver.out, "DIFFERENT")) << ver.out;
  const CtlResult st = d.ctl({"--json", "store"});
  EXPECT_EQ(st.code, 8) << st.err;
  EXPECT_TRUE(contains(st.err, "DIFFERENT")) << st.err;
  EXPECT_EQ(st.doc()["error"]["code"], "not_verified");
  EXPECT_EQ(d.ctl({"--json", "calibration"}).doc()["state"], "active") << "nothing was stored";
  EXPECT_FALSE(fs::exists(rec + "/store.json"));
  // --force needs a reason; with one the override is recorded.
  EXPECT_EQ(d.ctl({"store", "--force"}).code, 2);
  const CtlResult forced = d.ctl({"--json", "store", "--force", "--reason", "bench check of the NV path"});
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_TRUE(forced.doc()["forced"].get<bool>());
  const json sj = read_json(rec + "/store.json");
  EXPECT_TRUE(sj["forced"].get<bool>());
  EXPECT_EQ(sj["force_reason"], "bench check of the NV path");
  EXPECT_EQ(sj["verified"], "different");
  EXPECT_EQ(d.ctl({"--json", "calibration"}).doc()["state"], "stored");
  // calibrate, verify and store are in the log at info level.
  const std::string log = read_file(dir / "ahrsd.log");
  EXPECT_TRUE(contains(log, "calibrate on the device")) << log;
  EXPECT_TRUE(contains(log, "verify on-device run")) << log;
  EXPECT_TRUE(contains(log, "store refused")) << log;
  EXPECT_TRUE(contains(log, "FORCED")) << log;
}

TEST(TrustE2E, VerifyChecksTheRunTheBoardAppliesAHostRunSaysSo) {
  TempDir dir("trust-host");
  Emulator emu(dir, "board", opts("EMU-TH"));
  Daemon d(dir, {emu.link()});
  ASSERT_EQ(d.ctl(cat({"calibrate", "--on-device", "--seed", "7"}, kSmallRun)).code, 0);
  ASSERT_EQ(d.ctl({"verify"}).code, 0);
  const CtlResult host = d.ctl({"--json", "calibrate", "--host", "--method", "lm", "--samples", "1200"});
  ASSERT_EQ(host.code, 0) << host.err;
  const std::string host_run = host.doc()["run_id"];
  // verify now checks the host run, not the older on-device one, and says what it checked.
  const CtlResult human = d.ctl({"verify"});
  ASSERT_EQ(human.code, 0) << human.err;
  EXPECT_TRUE(contains(human.out, "HOST run " + host_run)) << human.out;
  EXPECT_TRUE(contains(human.out, "nothing ran on the board to replay")) << human.out;
  EXPECT_FALSE(contains(human.out, "IDENTICAL: the host replay")) << human.out;
  const json v = d.ctl({"--json", "verify"}).doc();
  EXPECT_EQ(v["kind"], "host");
  EXPECT_EQ(v["run_id"], host_run);
  EXPECT_FALSE(v["replayed"].get<bool>());
  EXPECT_TRUE(v["applied_matches_upload"].get<bool>());
  EXPECT_EQ(v["host_gate"], "passed");
  // A host run that passed its gates may be stored; its record gets store.json.
  const CtlResult st = d.ctl({"--json", "store"});
  ASSERT_EQ(st.code, 0) << st.err;
  EXPECT_EQ(st.doc()["run_id"], host_run);
  EXPECT_FALSE(st.doc()["forced"].get<bool>());
  EXPECT_TRUE(fs::exists(host.doc()["record"].get<std::string>() + "/store.json"));
  // rls fits no off-diagonal: it does not claim all nine genes.
  const CtlResult rls = d.ctl({"calibrate", "--host", "--method", "rls", "--samples", "1200"});
  ASSERT_EQ(rls.code, 0) << rls.err;
  EXPECT_FALSE(contains(rls.out, "all nine")) << rls.out;
  EXPECT_TRUE(contains(rls.out, "dx0 dx1 dx2 k00 k11 k22 (the others 0")) << rls.out;
}

TEST(TrustE2E, PhysicalTermsShowTheRealHardIronOfRouv) {
  TempDir dir("trust-phys");
  Emulator emu(dir, "board", opts("EMU-TP"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl({"--json", "calibrate", "--host", "--method", "lm", "--samples", "2000"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  const json ph = cal.doc()["result"]["physical"];
  // The truth of the emulator's rouv board: (-125, 30, -40) µT in sensor axes.
  const double truth[3] = {-125, 30, -40};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ph["hard_iron_ut"][i].get<double>(), truth[i], 3.0) << i;
  // The fitted field as the sensor sees it (its soft-iron gains included): the normalisation's.
  EXPECT_DOUBLE_EQ(ph["field_ut"].get<double>(), cal.doc()["result"]["normalisation"]["scale"].get<double>());
  EXPECT_GT(ph["residual_rms_ut"].get<double>(), 0.0);
  EXPECT_NEAR(ph["residual_rms_percent"].get<double>(),
              100.0 * cal.doc()["result"]["fitness"]["rms"].get<double>(), 1e-9);
  EXPECT_EQ(ph["soft_iron"].size(), 3u);
  const json rec = read_json(cal.doc()["record"].get<std::string>() + "/result.json");
  EXPECT_EQ(rec["physical"]["hard_iron_ut"], ph["hard_iron_ut"]);
  // On the device too, and on the screen.
  const CtlResult dev = d.ctl(cat({"calibrate", "--on-device", "--seed", "3"}, {"--samples", "2000", "--generations", "2000"}));
  ASSERT_EQ(dev.code, 0) << dev.err;
  EXPECT_TRUE(contains(dev.out, "hard iron")) << dev.out;
  EXPECT_TRUE(contains(dev.out, "soft iron W")) << dev.out;
  EXPECT_TRUE(contains(dev.out, "of the field")) << dev.out;
  const json last = wait_run(d, [](const json&) { return true; });
  const json dres = read_json(last["dir"].get<std::string>() + "/result.json");
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(dres["physical"]["hard_iron_ut"][i].get<double>(), truth[i], 6.0) << i;
}

TEST(TrustE2E, CtrlCOnCalibrateCancelsTheBoardsRunAndSaysSo) {
  TempDir dir("trust-int");
  Emulator emu(dir, "board", opts("EMU-TI", 2));
  Daemon d(dir, {emu.link()});
  auto cal = d.ctl_async({"calibrate", "--on-device", "--seed", "4"}, "cal");
  ASSERT_TRUE(wait_text(cal->err_path(), "collecting")) << read_file(cal->err_path());
  ::kill(cal->pid(), SIGINT);
  const CtlResult r = Daemon::finish(*cal, 60);
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_TRUE(contains(r.err, "cancelling run")) << r.err;
  EXPECT_TRUE(contains(r.err, "cancelled")) << r.err;
  EXPECT_TRUE(contains(r.err, "nothing was applied")) << r.err;
  const json run = wait_run(d, [](const json& x) { return x["status"] != "running"; });
  EXPECT_EQ(run["status"], "cancelled");
  EXPECT_TRUE(contains(run["reason"].get<std::string>(), "interrupted")) << run.dump();
  const json rj = read_json(run["dir"].get<std::string>() + "/run.json");
  EXPECT_EQ(rj["status"], "cancelled");
  EXPECT_TRUE(rj["finished_utc"].is_string());
  EXPECT_EQ(d.ctl({"--json", "calibration"}).doc()["state"], "none") << "nothing was applied";
  EXPECT_EQ(d.ctl({"store"}).code, 8);
}

TEST(TrustE2E, AClientGoneCancelsItsRunUnlessDetached) {
  TempDir dir("trust-gone");
  Emulator emu(dir, "board", opts("EMU-TG", 2));
  Daemon d(dir, {emu.link()});
  {
    RawSocket s(d.socket());
    s.send(R"({"id": 1, "cmd": "calibrate", "seed": 2})" "\n");
    json started;
    for (int i = 0; i < 50 && started.is_null(); ++i) {
      const json e = json::parse(s.line(30));
      if (e.value("event", "") == "started") started = e;
    }
    ASSERT_FALSE(started.is_null());
  }  // the client goes away
  const json run = wait_run(d, [](const json& x) { return x["status"] != "running"; });
  EXPECT_EQ(run["status"], "cancelled");
  EXPECT_TRUE(contains(run["reason"].get<std::string>(), "client went away")) << run.dump();
  // Detached: ahrsctl returns at once, the run goes on to its end.
  const CtlResult det = d.ctl(cat({"calibrate", "--on-device", "--detach", "--seed", "3"}, kSmallRun));
  ASSERT_EQ(det.code, 0) << det.err;
  EXPECT_TRUE(contains(det.out, "detached")) << det.out;
  const json done = wait_run(d, [](const json& x) { return x["status"] != "running"; }, 120);
  EXPECT_EQ(done["status"], "ok") << done.dump();
  EXPECT_EQ(d.ctl({"verify"}).code, 0);
}

TEST(TrustE2E, FailedRunsEndWithAStatusAndAReason) {
  TempDir dir("trust-fail");
  auto emu = std::make_unique<Emulator>(dir, "board", opts("EMU-TF", 2));
  Daemon d(dir, {emu->link()});
  // The board reboots during the run: lost, and said so in the record.
  auto cal = d.ctl_async({"--json", "calibrate", "--on-device", "--seed", "4"}, "cal");
  ASSERT_TRUE(wait_text(cal->err_path(), "collecting")) << read_file(cal->err_path());
  emu->kill();
  emu = std::make_unique<Emulator>(dir, "board", opts("EMU-TF", 2));
  const CtlResult r = Daemon::finish(*cal, 120);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "rebooted")) << r.err;
  const json err = r.doc()["error"];
  EXPECT_EQ(err["code"], "board_rebooted");
  EXPECT_EQ(err["command"], "calibrate");
  EXPECT_TRUE(err["run_id"].is_string()) << r.out;
  const json run = wait_run(d, [](const json& x) { return x["status"] != "running"; }, 5);
  EXPECT_EQ(run["status"], "board_rebooted");
  EXPECT_EQ(run["run_id"], err["run_id"]);
  EXPECT_TRUE(contains(run["reason"].get<std::string>(), "rebooted")) << run.dump();
  EXPECT_EQ(read_json(run["dir"].get<std::string>() + "/run.json")["status"], "board_rebooted");
}

TEST(TrustE2E, AGateRefusalHasItsExitCodeAndOneJsonErrorObject) {
  TempDir dir("trust-gate");
  Emulator emu(dir, "board", opts("EMU-TQ", 40, "", {"--preset", "rouv", "--envelope", "3", "--seed", "5"}));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", "3", "--samples", "2048",
                               "--generations", "1000", "--genes", "all"});
  EXPECT_EQ(cal.code, 7) << cal.err;
  const json err = cal.doc()["error"];
  EXPECT_EQ(err["code"], "gate_refused");
  EXPECT_EQ(err["exit_code"], 7);
  EXPECT_EQ(err["board"], "EMU-TQ");
  EXPECT_TRUE(contains(err["message"].get<std::string>(), "quality gate")) << err.dump();
  const json run = wait_run(d, [](const json&) { return true; });
  EXPECT_EQ(run["run_id"], err["run_id"]);
  EXPECT_NE(run["status"], "running");
  EXPECT_TRUE(contains(run["reason"].get<std::string>(), "quality gate")) << run.dump();
}

TEST(TrustE2E, ExitCodesJsonErrorsAndOptionsThatWouldMislead) {
  TempDir dir("trust-codes");
  Emulator emu(dir, "board", opts("EMU-TC", 2));
  Daemon d(dir, {emu.link()});
  const CtlResult nf = d.ctl({"--json", "--board", "NOPE", "info"});
  EXPECT_EQ(nf.code, 4);
  const json e = nf.doc()["error"];
  EXPECT_EQ(e["code"], "board_not_found");
  EXPECT_EQ(e["command"], "info");
  EXPECT_EQ(e["board"], "NOPE");
  EXPECT_TRUE(contains(e["message"].get<std::string>(), "NOPE"));
  Process nd({AHRSCTL_BIN, "--json", "--socket", dir / "nowhere.sock", "ping"}, dir / "nd.out", dir / "nd.err");
  EXPECT_EQ(nd.wait(30), 3);
  EXPECT_EQ(json::parse(read_file(dir / "nd.out"))["error"]["code"], "no_daemon");
  const CtlResult usage = d.ctl({"--json", "stream", "--count", "zero"});
  EXPECT_EQ(usage.code, 2);
  EXPECT_EQ(usage.doc()["error"]["code"], "usage");
  const CtlResult bogus = d.ctl({"bogus"});
  EXPECT_EQ(bogus.code, 2);
  EXPECT_TRUE(contains(bogus.err, "unknown command 'bogus'")) << bogus.err;
  const CtlResult lm = d.ctl({"calibrate", "--on-device", "--method", "lm"});
  EXPECT_EQ(lm.code, 2);
  EXPECT_TRUE(contains(lm.err, "--method is for --host")) << lm.err;
  const CtlResult decl = d.ctl({"heading", "--declination", "5"});
  EXPECT_EQ(decl.code, 2);
  EXPECT_TRUE(contains(decl.err, "--true")) << decl.err;
  EXPECT_EQ(d.ctl({"--json", "heading", "--true", "--declination", "5", "--count", "2"}).doc()["received"], 2);
  // Busy: a detached run holds the board.
  ASSERT_EQ(d.ctl({"calibrate", "--on-device", "--detach", "--seed", "1"}).code, 0);
  const CtlResult busy = d.ctl({"--json", "calibrate", "--host", "--method", "lm"});
  EXPECT_EQ(busy.code, 6) << busy.err;
  EXPECT_EQ(busy.doc()["error"]["code"], "board_busy");
  const CtlResult cancel = d.ctl({"cancel"});
  EXPECT_EQ(cancel.code, 0) << cancel.err;
  const json run = wait_run(d, [](const json& x) { return x["status"] != "running"; });
  EXPECT_EQ(run["status"], "cancelled");
  const CtlResult help = d.ctl({"--help"});
  EXPECT_TRUE(contains(help.out, "5 board offline")) << help.out;
  EXPECT_TRUE(contains(help.out, "8 verification DIFFERENT")) << help.out;
}

TEST(TrustE2E, ManualSwingWithoutATerminalAndSwingFilesAgree) {
  TempDir dir("trust-swing");
  Emulator emu(dir, "board", opts("EMU-TS", 10));
  Daemon d(dir, {emu.link()});
  const CtlResult manual = d.ctl({"swing", "--manual"});
  EXPECT_EQ(manual.code, 1);
  EXPECT_TRUE(contains(manual.err, "nobody can turn the board")) << manual.err;
  EXPECT_FALSE(contains(manual.err, "has no turntable")) << manual.err;
  const std::string out = dir / "swing1";
  const CtlResult sw = d.ctl({"--json", "swing", "--settle", "0.5", "--average", "10", "--out", out + "/"});
  ASSERT_LE(sw.code, 1) << sw.err;
  const json doc = sw.doc();
  for (const auto& f : doc["files"]) EXPECT_FALSE(contains(f.get<std::string>(), "//")) << f;
  const json file = read_json(out + "/swing.json");
  std::ifstream csv(out + "/swing.csv");
  std::string line;
  std::getline(csv, line);
  size_t i = 0;
  while (std::getline(csv, line)) {
    ASSERT_LT(i, file["rows"].size());
    EXPECT_EQ(std::stoi(line.substr(0, line.find(','))), file["rows"][i]["index"].get<int>()) << line;
    ++i;
  }
  EXPECT_EQ(i, file["rows"].size());
}

}  // namespace
}  // namespace daemon_test
