// ahrsd and ahrsctl end to end: real ahrs-emu boards on temporary ptys, the real daemon on a
// temporary socket and data dir, driven through the real ahrsctl. Reduced dataset sizes and
// generation counts, and --speed on the emulator, keep each case to seconds.
#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "ahrs/hostcal/csv.hpp"
#include "harness.hpp"

namespace daemon_test {
namespace {

const std::vector<std::string> kSmallRun = {"--samples", "1000", "--generations", "300"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The float a JSON number carries (the daemon writes every float exactly as a double).
uint32_t bits(const json& v) { return std::bit_cast<uint32_t>(static_cast<float>(v.get<double>())); }

void expect_same_floats(const json& a, const json& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(bits(a[i]), bits(b[i])) << what << "[" << i << "]";
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return json::parse(in);
}

// Emulator options of a test: its serial, then what differs from the defaults.
EmuOptions opts(std::string serial, double speed = 10, std::string fault = "", std::string nv = "",
                std::vector<std::string> extra = {}) {
  EmuOptions o;
  o.serial = std::move(serial);
  o.speed = speed;
  o.fault = std::move(fault);
  o.nv = std::move(nv);
  o.extra = std::move(extra);
  return o;
}

TEST(AhrsdE2E, InfoPingAndBoards) {
  TempDir dir("info");
  Emulator emu(dir, "board", opts("EMU-INFO-7"));
  Daemon d(dir, {emu.link()});
  const CtlResult human = d.ctl({"info"});
  ASSERT_EQ(human.code, 0) << human.err;
  EXPECT_NE(human.out.find("EMU-INFO-7"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("emu-rouv"), std::string::npos) << human.out;
  const json info = d.ctl({"--json", "info"}).doc();
  EXPECT_EQ(info["id"], "EMU-INFO-7");
  EXPECT_EQ(info["state"], "online");
  EXPECT_EQ(info["port"], emu.link());
  EXPECT_EQ(info["info"]["serial"], "EMU-INFO-7");
  EXPECT_EQ(info["info"]["protocol_version"], 1);
  EXPECT_EQ(bits(info["info"]["mag_scale"]), std::bit_cast<uint32_t>(0.015f));
  EXPECT_EQ(info["calibration"]["state"], "none");
  const json ping = d.ctl({"--json", "--board", "EMU-INFO-7", "ping"}).doc();
  EXPECT_GT(ping["device_time_us"].get<uint64_t>(), 0u);
  const json boards = d.ctl({"--json", "boards"}).doc();
  ASSERT_EQ(boards["boards"].size(), 1u);
  EXPECT_EQ(boards["boards"][0]["link"]["crc_errors"], 0);
  // --help everywhere, exit 0.
  for (const char* cmd : {"ports", "boards", "info", "ping", "stream", "calibrate", "verify", "store",
                          "erase", "calibration", "heading", "cancel", "turntable", "runs"}) {
    const CtlResult h = d.ctl({cmd, "--help"});
    EXPECT_EQ(h.code, 0) << cmd;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << cmd;
  }
  const CtlResult ports = d.ctl({"--json", "ports"});
  EXPECT_EQ(ports.code, 0) << ports.err;
  EXPECT_TRUE(ports.doc()["ports"].is_array());
  EXPECT_EQ(d.stop(), 0);
  EXPECT_FALSE(fs::exists(d.socket())) << "the socket is removed at exit";
}

TEST(AhrsdE2E, Streams2000SamplesWithoutAGap) {
  TempDir dir("stream");
  // 200 samples/s: the emulator's 4 KB transmit queue and the pty hold about half a second of
  // them, so a daemon starved of CPU for a while on a loaded machine still loses none.
  Emulator emu(dir, "board", opts("EMU-STREAM", 2));
  Daemon d(dir, {emu.link()});
  const std::string csv = dir / "samples.csv";
  const CtlResult r = d.ctl({"--json", "stream", "--count", "2000", "--out", csv});
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = r.doc();
  EXPECT_EQ(s["received"], 2000);
  EXPECT_EQ(s["lost_samples"], 0);
  EXPECT_EQ(s["gaps"], 0);
  EXPECT_EQ(s["link"]["lost_events"], 0);
  EXPECT_EQ(s["link"]["crc_errors"], 0);
  EXPECT_EQ(s["last_seq"].get<uint32_t>() - s["first_seq"].get<uint32_t>(), 1999u);
  // The CSV: the header and 2000 consecutive samples in µT, g and °/s, readable as magcal reads.
  const ahrs::hostcal::Recording rec = ahrs::hostcal::read_csv(csv);
  ASSERT_EQ(rec.mag.size(), 2000u);
  EXPECT_TRUE(rec.has_acc);
  EXPECT_TRUE(rec.has_gyro);
  ASSERT_TRUE(rec.has_time);
  for (size_t i = 1; i < rec.t_s.size(); ++i)
    ASSERT_NEAR(rec.t_s[i] - rec.t_s[i - 1], 0.01, 1e-6) << "sample " << i;  // 100 Hz
  for (size_t i = 0; i < rec.mag.size(); ++i) {
    const double g = std::hypot(rec.acc[i][0], rec.acc[i][1], rec.acc[i][2]);
    EXPECT_NEAR(g, 1.0, 0.1) << "sample " << i;  // the accelerometer in g
    const double b = std::hypot(rec.mag[i][0], rec.mag[i][1], rec.mag[i][2]);
    EXPECT_GT(b, 20.0);  // the rouv board's distorted field in µT: 50 µT earth + ~135 µT iron
    EXPECT_LT(b, 400.0);
  }
  // --raw: the same columns in integer counts.
  const CtlResult raw = d.ctl({"stream", "--count", "20", "--raw"});
  ASSERT_EQ(raw.code, 0) << raw.err;
  std::istringstream lines(raw.out);
  std::string line;
  // The preamble: what a count is in each group (magcal fit reads it), then the header.
  std::getline(lines, line);
  EXPECT_EQ(line, "# ahrsbench stream: sensor counts; t_s device seconds");
  for (const char* group : {"# mag: counts of ", "# acc: counts of ", "# gyro: counts of "}) {
    std::getline(lines, line);
    EXPECT_EQ(line.rfind(group, 0), 0u) << line;
  }
  std::getline(lines, line);
  EXPECT_EQ(line, "t_s,seq,mx,my,mz,ax,ay,az,gx,gy,gz");
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    std::istringstream fields(line);
    std::string f;
    std::getline(fields, f, ',');  // t_s: seconds
    for (int col = 0; col < 10; ++col) {
      ASSERT_TRUE(std::getline(fields, f, ',')) << line;
      size_t used = 0;
      (void)std::stoll(f, &used);
      EXPECT_EQ(used, f.size()) << "not an integer: " << f << " in " << line;
    }
  }
  EXPECT_EQ(rows, 20);
}

TEST(AhrsdE2E, OnDeviceCalibrationVerifiesBitIdentical) {
  TempDir dir("ondev");
  Emulator emu(dir, "board", opts("EMU-CAL"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl(cat({"--json", "calibrate", "--on-device", "--seed", "11"}, kSmallRun));
  ASSERT_EQ(cal.code, 0) << cal.err;
  const json c = cal.doc();
  EXPECT_EQ(c["status"], "ok");
  EXPECT_EQ(c["result"]["seed"], 11);
  EXPECT_EQ(c["result"]["generations"], 300);
  EXPECT_EQ(c["result"]["samples"], 1000);
  // Plain progress lines on stderr (not a terminal): collecting, fitting, downloading.
  EXPECT_NE(cal.err.find("collecting"), std::string::npos) << cal.err;
  EXPECT_NE(cal.err.find("fitting"), std::string::npos) << cal.err;
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.err << ver.out;
  const json v = ver.doc();
  EXPECT_TRUE(v["identical"].get<bool>());
  EXPECT_TRUE(v["differences"].empty());
  ASSERT_EQ(v["genes"].size(), 9u);
  for (const auto& g : v["genes"]) EXPECT_EQ(g["board_bits"], g["host_bits"]) << g["name"];
  EXPECT_EQ(v["run_id"], c["run_id"]);
  EXPECT_TRUE(v["dataset"]["matches_result"].get<bool>());
  // The lm optimum is at most as good as the GA's; a few hundred generations get close.
  EXPECT_GE(v["reference"]["sse_excess_percent"].get<double>(), -1e-3);
  EXPECT_LT(v["reference"]["sse_excess_percent"].get<double>(), 50.0);
  // The record: every file whole, the dataset exactly the board's (1000 samples in counts).
  const std::string rec = c["record"];
  for (const char* f : {"run.json", "board.json", "settings.json", "result.json", "verification.json"})
    EXPECT_NO_THROW(read_json(rec + "/" + f)) << f;
  EXPECT_EQ(read_json(rec + "/run.json")["status"], "ok");
  EXPECT_EQ(read_json(rec + "/settings.json")["seed"], 11);
  EXPECT_TRUE(read_json(rec + "/verification.json")["identical"].get<bool>());
  const ahrs::hostcal::Recording ds = ahrs::hostcal::read_csv(rec + "/dataset.csv");
  EXPECT_EQ(ds.mag.size(), 1000u);
  for (const fs::directory_entry& e : fs::directory_iterator(rec))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "no temporary left: " << e.path();
  const json runs = d.ctl({"--json", "runs"}).doc();
  ASSERT_EQ(runs["runs"].size(), 1u);
  EXPECT_EQ(runs["runs"][0]["verified"], "identical");
  EXPECT_EQ(runs["runs"][0]["status"], "ok");
  // The human output of verify says so too.
  const CtlResult human = d.ctl({"verify"});
  EXPECT_EQ(human.code, 0);
  EXPECT_NE(human.out.find("IDENTICAL"), std::string::npos) << human.out;
}

TEST(AhrsdE2E, WrongResultFaultMakesVerifyFail) {
  TempDir dir("wrong");
  Emulator emu(dir, "board", opts("EMU-WRONG", 10, "wrong-result"));
  Daemon d(dir, {emu.link()});
  const CtlResult cal = d.ctl(cat({"calibrate", "--on-device", "--seed", "5"}, kSmallRun));
  ASSERT_EQ(cal.code, 0) << cal.err;
  const CtlResult ver = d.ctl({"--json", "verify"});
  EXPECT_EQ(ver.code, 8);
  EXPECT_NE(ver.err.find("differs from the board in dx0"), std::string::npos) << ver.err;
  const json v = ver.doc();
  EXPECT_FALSE(v["identical"].get<bool>());
  // Exactly the gene the fault changed differs; the dataset and the normalisation do not.
  EXPECT_EQ(v["differences"], json::array({"dx0"}));
  EXPECT_TRUE(v["dataset"]["matches_result"].get<bool>());
  EXPECT_EQ(d.ctl({"--json", "runs"}).doc()["runs"][0]["verified"], "different");
}

TEST(AhrsdE2E, HostCalibrationUploadedAndReadBack) {
  TempDir dir("host");
  Emulator emu(dir, "board", opts("EMU-HOST"));
  Daemon d(dir, {emu.link()});
  for (const char* method : {"lm", "rls", "ga"}) {
    const CtlResult r = d.ctl({"--json", "calibrate", "--host", "--method", method, "--samples",
                               "1200", "--generations", "500", "--seed", "3"});
    ASSERT_EQ(r.code, 0) << method << ": " << r.err;
    const json c = r.doc();
    EXPECT_EQ(c["read_back"], "identical");
    const json cal = d.ctl({"--json", "calibration"}).doc();
    EXPECT_EQ(cal["state"], "active");
    EXPECT_EQ(cal["params"]["source"], "host_upload");
    EXPECT_EQ(cal["params"]["method"], method);
    // What the board applies is exactly what the host fitted and uploaded.
    expect_same_floats(cal["params"]["genes"], c["result"]["uploaded"]["genes"], "genes");
    expect_same_floats(cal["params"]["genes"], c["result"]["solution"], "solution");
    expect_same_floats(cal["params"]["centre"], c["result"]["normalisation"]["centre_counts"], "centre");
    EXPECT_EQ(bits(cal["params"]["scale"]), bits(c["result"]["normalisation"]["scale_counts"]));
    EXPECT_LT(c["result"]["fitness"]["rms"].get<double>(), 0.05) << method;
  }
  const json runs = d.ctl({"--json", "runs"}).doc();
  EXPECT_EQ(runs["runs"].size(), 3u);
  // A heading after calibration says it is calibrated.
  const json h = d.ctl({"--json", "heading", "--count", "5"}).doc();
  EXPECT_EQ(h["received"], 5);
  EXPECT_TRUE(h["calibrated"].get<bool>());
}

TEST(AhrsdE2E, StoredCalibrationSurvivesAnEmulatorRestart) {
  TempDir dir("store");
  const std::string nv = dir / "nv.bin";
  auto emu = std::make_unique<Emulator>(dir, "board", opts("EMU-NV", 10, "", nv));
  Daemon d(dir, {emu->link()});
  ASSERT_EQ(d.ctl(cat({"calibrate", "--on-device", "--seed", "9"}, kSmallRun)).code, 0);
  ASSERT_EQ(d.ctl({"verify"}).code, 0);  // store takes only a verified run
  const CtlResult st = d.ctl({"--json", "store"});
  ASSERT_EQ(st.code, 0) << st.err;
  const json before = d.ctl({"--json", "calibration"}).doc();
  EXPECT_EQ(before["state"], "stored");
  EXPECT_EQ(before["active_slot"], st.doc()["slot"]);
  ASSERT_EQ(emu->stop(), 0);
  emu = std::make_unique<Emulator>(dir, "board", opts("EMU-NV", 10, "", nv));
  ASSERT_TRUE(d.wait_online("EMU-NV", 30));
  const json after = d.ctl({"--json", "calibration"}).doc();
  EXPECT_EQ(after["state"], "stored");
  EXPECT_EQ(after["params"]["source"], "on_device_ga");
  expect_same_floats(after["params"]["genes"], before["params"]["genes"], "genes");
  expect_same_floats(after["params"]["centre"], before["params"]["centre"], "centre");
  EXPECT_EQ(bits(after["params"]["scale"]), bits(before["params"]["scale"]));
  const json boards = d.ctl({"--json", "boards"}).doc();
  EXPECT_GE(boards["boards"][0]["link"]["reboots"].get<int>(), 1);
  // erase: the slots go, the calibration stays applied (active) until the next reset.
  const CtlResult er = d.ctl({"--json", "erase"});
  ASSERT_EQ(er.code, 0) << er.err;
  EXPECT_EQ(d.ctl({"--json", "calibration"}).doc()["state"], "active");
  // SIGTERM: a clean exit, the socket removed.
  EXPECT_EQ(d.stop(), 0);
  EXPECT_FALSE(fs::exists(d.socket()));
  const std::string log = read_file(dir / "ahrsd.log");
  EXPECT_NE(log.find("shutting down (SIGTERM)"), std::string::npos);
}

TEST(AhrsdE2E, FaultyLinkEveryCommandCompletesAndNoCorruptedValueIsAccepted) {
  TempDir dir("faults");
  Emulator emu(dir, "board", opts("EMU-FAULTY", 10, "flip=0.001,drop=0.001", "", {"--seed", "4"}));
  Daemon d(dir, {emu.link()}, {"--reply-timeout-ms", "100"});
  // info: the serial arrives intact (a corrupted frame fails its CRC and is retried).
  const json info = d.ctl({"--json", "info"}).doc();
  EXPECT_EQ(info["info"]["serial"], "EMU-FAULTY");
  EXPECT_EQ(d.ctl({"ping"}).code, 0);
  const CtlResult s = d.ctl({"--json", "stream", "--count", "300"});
  ASSERT_EQ(s.code, 0) << s.err;
  const json sj = s.doc();
  std::set<uint32_t> seqs;
  for (const auto& x : sj["samples"]) seqs.insert(x["seq"].get<uint32_t>());
  EXPECT_EQ(seqs.size(), 300u) << "no sample twice";
  EXPECT_EQ(sj["lost_samples"].get<uint64_t>(), sj["last_seq"].get<uint64_t>() - sj["first_seq"].get<uint64_t>() + 1 - 300);
  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", "21", "--samples",
                               "500", "--divider", "2", "--generations", "200"});
  ASSERT_EQ(cal.code, 0) << cal.err;
  // The dataset downloaded over the faulty link has the board's CRC and replays bit for bit.
  const CtlResult ver = d.ctl({"--json", "verify"});
  ASSERT_EQ(ver.code, 0) << ver.err;
  EXPECT_TRUE(ver.doc()["identical"].get<bool>());
  // 600 samples, one in two: 12 s of the manoeuvre, about a full turn.
  const CtlResult host = d.ctl({"--json", "calibrate", "--host", "--method", "lm", "--samples",
                                "600", "--divider", "2"});
  ASSERT_EQ(host.code, 0) << host.err;
  EXPECT_EQ(host.doc()["read_back"], "identical");
  ASSERT_EQ(d.ctl({"store"}).code, 0);
  const json cal_state = d.ctl({"--json", "calibration"}).doc();
  EXPECT_EQ(cal_state["state"], "stored");
  expect_same_floats(cal_state["params"]["genes"], host.doc()["result"]["uploaded"]["genes"], "genes");
  ASSERT_EQ(d.ctl({"--json", "heading", "--count", "5"}).code, 0);
  // The faults were real: the link counted CRC errors and retried.
  const json b = d.ctl({"--json", "boards"}).doc()["boards"][0]["link"];
  EXPECT_GT(b["crc_errors"].get<int>() + b["short_frames"].get<int>(), 0);
  EXPECT_GT(b["retries"].get<int>(), 0);
}

TEST(AhrsdE2E, DaemonReconnectsAfterTheEmulatorIsKilledAndRestarted) {
  TempDir dir("restart");
  auto emu = std::make_unique<Emulator>(dir, "board", opts("EMU-BACK"));
  Daemon d(dir, {emu->link()});
  const json first = d.ctl({"--json", "info"}).doc();
  RawSocket events(d.socket());
  events.send("{\"id\": 1, \"cmd\": \"subscribe\"}\n");
  EXPECT_TRUE(events.reply()["ok"].get<bool>());
  emu->kill();
  // The daemon notices (the port went away) and says so plainly.
  bool offline = false;
  for (int i = 0; i < 100 && !offline; ++i) {
    const json b = d.ctl({"--json", "boards"}).doc()["boards"][0];
    offline = b["state"] != "online";
    if (!offline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(offline);
  const CtlResult p = d.ctl({"ping"});
  EXPECT_EQ(p.code, 5);
  EXPECT_NE(p.err.find("offline"), std::string::npos) << p.err;
  emu = std::make_unique<Emulator>(dir, "board", opts("EMU-BACK"));
  ASSERT_TRUE(d.wait_online("EMU-BACK", 30)) << "the daemon took the board back by itself";
  EXPECT_EQ(d.ctl({"ping"}).code, 0);
  const json second = d.ctl({"--json", "info"}).doc();
  EXPECT_NE(second["info"]["boot_id"], first["info"]["boot_id"]);
  const json link = d.ctl({"--json", "boards"}).doc()["boards"][0]["link"];
  EXPECT_GE(link["port_losses"].get<int>(), 1);
  EXPECT_GE(link["sessions"].get<int>(), 2);
  // The subscribed connection was told: the port closed, then the board came back rebooted.
  std::vector<std::string> states;
  while (states.empty() || states.back() != "rebooted") {
    const json e = events.reply(30);
    ASSERT_EQ(e["event"], "board") << e.dump();
    EXPECT_EQ(e["board"], "EMU-BACK");
    states.push_back(e["state"]);
  }
  EXPECT_EQ(states.front(), "closed");
  EXPECT_NE(std::find(states.begin(), states.end(), "online"), states.end());
}

TEST(AhrsdE2E, MalformedControlRequestsGetAnErrorAndTheDaemonCarriesOn) {
  TempDir dir("malformed");
  Emulator emu(dir, "board", opts("EMU-MAL"));
  Daemon d(dir, {emu.link()});
  RawSocket s(d.socket());
  auto error_code = [&](const std::string& line) {
    s.send(line);
    const json r = s.reply();
    EXPECT_FALSE(r["ok"].get<bool>()) << line;
    return r["error"]["code"].get<std::string>();
  };
  EXPECT_EQ(error_code("this is not json\n"), "bad_request");
  EXPECT_EQ(error_code("{\"id\": 1, \"cmd\": \"ping\"\n"), "bad_request");  // cut short
  EXPECT_EQ(error_code("[1, 2, 3]\n"), "bad_request");
  EXPECT_EQ(error_code(std::string("\x01\x02\xff\xfe\x00garbage\n", 13)), "bad_request");
  EXPECT_EQ(error_code("{\"cmd\": \"ping\"}\n"), "bad_request");  // no id
  EXPECT_EQ(error_code("{\"id\": 2}\n"), "bad_request");          // no cmd
  EXPECT_EQ(error_code("{\"id\": {}, \"cmd\": \"ping\"}\n"), "bad_request");
  EXPECT_EQ(error_code("{\"id\": 3, \"cmd\": \"launch\"}\n"), "unknown_command");
  EXPECT_EQ(error_code("{\"id\": 4, \"cmd\": \"ping\", \"bogus\": 1}\n"), "bad_parameter");
  EXPECT_EQ(error_code("{\"id\": 5, \"cmd\": \"stream\", \"count\": -5}\n"), "bad_parameter");
  EXPECT_EQ(error_code("{\"id\": 6, \"cmd\": \"stream\", \"count\": \"many\"}\n"), "bad_parameter");
  EXPECT_EQ(error_code("{\"id\": 7, \"cmd\": \"ping\", \"board\": \"NOPE\"}\n"), "board_not_found");
  // Oversize: 200 KB on one line (the limit is 64 KB), then the connection still works.
  EXPECT_EQ(error_code("{\"id\": 8, \"cmd\": \"ping\", \"pad\": \"" + std::string(200000, 'x') + "\"}\n"),
            "oversize");
  s.send("{\"id\": 9, \"cmd\": \"ping\"}\n");
  json ok = s.reply();
  EXPECT_TRUE(ok["ok"].get<bool>()) << ok.dump();
  EXPECT_EQ(ok["id"], 9);
  // Two requests in one write, answered in order; ids may be strings.
  s.send("{\"id\": \"a\", \"cmd\": \"boards\"}\n{\"id\": \"b\", \"cmd\": \"ping\"}\n");
  EXPECT_EQ(s.reply()["id"], "a");
  EXPECT_EQ(s.reply()["id"], "b");
  // Another client is served all along; the daemon is still up.
  EXPECT_EQ(d.ctl({"ping"}).code, 0);
  EXPECT_TRUE(d.process().running());
  // ahrsctl states its failures plainly, with distinct exit codes.
  const CtlResult nf = d.ctl({"--board", "NOPE", "ping"});
  EXPECT_EQ(nf.code, 4);
  EXPECT_EQ(nf.err, "ahrsctl: board not found: NOPE\n");
  const std::string nowhere = dir / "nowhere.sock";
  Process p({AHRSCTL_BIN, "--socket", nowhere, "ping"}, dir / "nd.out", dir / "nd.err");
  EXPECT_EQ(p.wait(30), 3);
  EXPECT_EQ(read_file(dir / "nd.err").rfind("ahrsctl: no daemon at " + nowhere, 0), 0u)
      << read_file(dir / "nd.err");
  const CtlResult usage = d.ctl({"stream", "--count", "zero"});
  EXPECT_EQ(usage.code, 2);
}

TEST(AhrsdE2E, TwoBoardsCalibratedConcurrently) {
  TempDir dir("two");
  Emulator a(dir, "board-a", opts("EMU-A1"));
  Emulator b(dir, "board-b", opts("EMU-B2", 10, "", "", {"--seed", "2"}));
  Daemon d(dir, {a.link(), b.link()});
  // Without --board the choice is ambiguous: said so.
  const CtlResult amb = d.ctl({"ping"});
  EXPECT_EQ(amb.code, 2);
  EXPECT_NE(amb.err.find("several boards"), std::string::npos) << amb.err;
  auto ca = d.ctl_async(cat({"--json", "--board", "EMU-A1", "calibrate", "--on-device", "--seed", "1"}, kSmallRun), "a");
  auto cb = d.ctl_async(cat({"--json", "--board", "EMU-B2", "calibrate", "--on-device", "--seed", "2"}, kSmallRun), "b");
  // While both run, the daemon answers others at once.
  EXPECT_EQ(d.ctl({"--board", "EMU-A1", "ping"}).code, 0);
  const CtlResult ra = Daemon::finish(*ca, 120);
  const CtlResult rb = Daemon::finish(*cb, 120);
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_EQ(ra.doc()["board"], "EMU-A1");
  EXPECT_EQ(rb.doc()["board"], "EMU-B2");
  EXPECT_NE(ra.doc()["result"]["solution"], rb.doc()["result"]["solution"]);
  for (const char* id : {"EMU-A1", "EMU-B2"}) {
    const CtlResult v = d.ctl({"--json", "--board", id, "verify"});
    ASSERT_EQ(v.code, 0) << id << ": " << v.err;
    EXPECT_TRUE(v.doc()["identical"].get<bool>()) << id;
  }
  // Records are kept per board serial.
  EXPECT_TRUE(fs::exists(d.data_dir() + "/boards/EMU-A1"));
  EXPECT_TRUE(fs::exists(d.data_dir() + "/boards/EMU-B2"));
  EXPECT_EQ(d.ctl({"--json", "--board", "EMU-B2", "runs"}).doc()["runs"].size(), 1u);
}

TEST(AhrsdE2E, WatchModeSignalsAndStartErrors) {
  TempDir dir("watch");
  Daemon d(dir, {}, {"--watch", "--watch-interval-ms", "200"});
  // Whatever USB serial ports this machine has are the boards; without one, "no board".
  const json boards = d.ctl({"--json", "boards"}).doc();
  const json ports = d.ctl({"--json", "ports"}).doc();
  for (const auto& b : boards["boards"]) {
    EXPECT_TRUE(b["watched"].get<bool>());
    bool listed = false;
    for (const auto& p : ports["ports"]) listed = listed || (p["name"] == b["port"] && p["transport"] == "usb");
    EXPECT_TRUE(listed) << b.dump();
  }
  if (boards["boards"].empty()) {
    const CtlResult p = d.ctl({"ping"});
    EXPECT_EQ(p.code, 4);
    EXPECT_EQ(p.err, "ahrsctl: no board: ahrsd has no port open\n");
  }
  // SIGHUP: the log is reopened (a rotated-away file is let go, a new one started).
  fs::rename(dir / "ahrsd.log", dir / "ahrsd.log.old");
  d.process().signal(SIGHUP);
  bool reopened = false;
  for (int i = 0; i < 200 && !reopened; ++i) {
    reopened = read_file(dir / "ahrsd.log").find("log reopened") != std::string::npos;
    if (!reopened) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  EXPECT_TRUE(reopened);
  EXPECT_TRUE(d.process().running());
  // A second daemon on the same socket refuses to start; so does one with no board to own.
  Process second({AHRSD_BIN, "--watch", "--socket", d.socket(), "--data-dir", dir / "data2"},
                 dir / "second.out", dir / "second.err");
  EXPECT_EQ(second.wait(30), 1);
  EXPECT_NE(read_file(dir / "second.err").find("another ahrsd is listening"), std::string::npos)
      << read_file(dir / "second.err");
  Process none({AHRSD_BIN, "--socket", dir / "x.sock"}, dir / "none.out", dir / "none.err");
  EXPECT_EQ(none.wait(30), 2);
  EXPECT_EQ(read_file(dir / "none.err"), "ahrsd: no board: give --port PATH or --watch (see ahrsd --help)\n");
  EXPECT_EQ(d.stop(), 0);
}

// --watch on a board that appears and goes: an emulator's pty linked into --watch-dir (as the
// udev rule links a USB adapter into /dev/ahrs) is taken up as a watched board; when the link
// goes, the board is dropped. This runs on every machine, USB serial ports or not.
TEST(AhrsdE2E, WatchTakesUpABoardThatAppearsAndDropsItWhenItGoes) {
  TempDir dir("watch-dir");
  Emulator emu(dir, "board", opts("EMU-WATCH"));
  const fs::path links = dir / "ahrs";
  fs::create_directories(links);
  Daemon d(dir, {}, {"--watch", "--watch-dir", links.string(), "--watch-interval-ms", "200"});
  const std::string port = (links / "EMU-WATCH").string();
  fs::create_symlink(emu.link(), port);
  ASSERT_TRUE(d.wait_online("EMU-WATCH", 30)) << read_file(dir / "ahrsd.log");
  json boards = d.ctl({"--json", "boards"}).doc();
  ASSERT_EQ(boards["boards"].size(), 1u) << boards.dump();
  EXPECT_EQ(boards["boards"][0]["port"], port);
  EXPECT_TRUE(boards["boards"][0]["watched"].get<bool>());
  EXPECT_EQ(d.ctl({"ping"}).code, 0);

  fs::remove(port);
  bool dropped = false;
  for (int i = 0; i < 150 && !dropped; ++i) {
    boards = d.ctl({"--json", "boards"}).doc();
    dropped = boards["boards"].empty();
    if (!dropped) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(dropped) << boards.dump();
  EXPECT_NE(read_file(dir / "ahrsd.log").find("port removed"), std::string::npos);
  EXPECT_EQ(d.ctl({"ping"}).code, 4);  // no board
  EXPECT_EQ(d.stop(), 0);
}

TEST(AhrsdE2E, SigtermDuringACalibrationAnswersTheClientAndExitsCleanly) {
  TempDir dir("sigterm");
  Emulator emu(dir, "board", opts("EMU-TERM", 2));
  Daemon d(dir, {emu.link()});
  auto cal = d.ctl_async({"calibrate", "--on-device", "--seed", "4"}, "long");
  // Wait until the run has started (its record exists), then stop the daemon.
  const fs::path board_dir = fs::path(d.data_dir()) / "boards" / "EMU-TERM";
  for (int i = 0; i < 400 && !(fs::exists(board_dir) && !fs::is_empty(board_dir)); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_TRUE(fs::exists(board_dir));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(d.stop(), 0);
  const CtlResult r = Daemon::finish(*cal, 30);
  EXPECT_EQ(r.code, 3);  // the daemon went away
  EXPECT_NE(r.err.find("ahrsctl: ahrsd is shutting down: board EMU-TERM goes on with run"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.socket()));
  // The record is whole: run.json says the run did not finish under this daemon.
  const fs::path run = fs::directory_iterator(board_dir)->path();
  EXPECT_EQ(read_json((run / "run.json").string())["status"], "running");
  EXPECT_NO_THROW(read_json((run / "settings.json").string()));
}

}  // namespace
}  // namespace daemon_test
