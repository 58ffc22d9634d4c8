// The Cortex-M4F image under QEMU (scripts/run-qemu --link) as the board of the real ahrsd,
// driven through the real ahrsctl, exactly as ahrs-emu or a USB board: info, a gap-free stream,
// an on-device calibration that the host replays bit for bit (the strongest proof that host
// verification means something: the board ran another instruction set), store, and the
// calibration still active after QEMU restarts with the same NV file and ahrsd reconnects.
// Built once per QEMU machine (tests/qemu/CMakeLists.txt): the machine, its image, the sensor
// model its `info` shows, the serial numbers' prefix and the test's size come from definitions.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <climits>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "qemu_harness.hpp"

#ifndef AHRS_E2E_MACHINE
#define AHRS_E2E_MACHINE "mps2-an386"
#define AHRS_E2E_ELF AHRS_FIRMWARE_ELF
#define AHRS_E2E_SUITE QemuDaemonE2E
#define AHRS_E2E_MODEL "emu-rouv"
#define AHRS_E2E_SERIAL "MPS2"
#define AHRS_E2E_SAMPLES 1000
#define AHRS_E2E_GENERATIONS 600
#endif

namespace qemu_test {
namespace {

QemuOptions machine_options(const std::string& serial_suffix) {
  QemuOptions o;
  o.machine = AHRS_E2E_MACHINE;
  o.elf = AHRS_E2E_ELF;
  o.serial = std::string(AHRS_E2E_SERIAL) + "-" + serial_suffix;
  return o;
}

using daemon_test::CtlResult;
using daemon_test::Daemon;
using json = nlohmann::json;
namespace fs = std::filesystem;

// The float a JSON number carries (the daemon writes every float exactly as a double).
uint32_t bits(const json& v) { return std::bit_cast<uint32_t>(static_cast<float>(v.get<double>())); }

void expect_same_floats(const json& a, const json& b, const std::string& what) {
  ASSERT_TRUE(a.is_array()) << what << ": " << a;
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(bits(a[i]), bits(b[i])) << what << "[" << i << "]";
}

json doc_of(const CtlResult& r, const std::string& what) {
  EXPECT_EQ(r.code, 0) << what << ": " << r.err;
  return r.doc();
}

// ahrsd's defaults, except the reply timeout: a QEMU board on an overloaded 2-core machine (the
// whole suite runs there twice, two tests at a time) can be descheduled for most of a second,
// which no USB board ever is, and 4 unanswered 200 ms attempts would take it offline and cost
// the samples sent while it reconnects. 4 x 500 ms rides that out; every check stays exact.
const std::vector<std::string> kDaemonArgs = {"--reply-timeout-ms", "500"};

// With --realtime (-icount sleep=on) the idle board's device time follows the wall clock, as a
// real board's does: 1000 samples at 100 Hz take 10 s, and the pty and the daemon keep up on a
// loaded machine (without it idle device time runs about 100x ahead and samples arrive far
// faster than a real board sends them).
TEST(AHRS_E2E_SUITE, InfoAndGapFreeStream) {
  TempDir dir("qemu-stream");
  QemuOptions o = machine_options("STREAM");
  o.seed = 7;
  o.realtime = true;
  QemuBoard board(dir, "board", o);
  Daemon d(dir, {board.link()}, kDaemonArgs);

  const CtlResult human = d.ctl({"info"});
  ASSERT_EQ(human.code, 0) << human.err;
  EXPECT_NE(human.out.find(o.serial), std::string::npos) << human.out;
  EXPECT_NE(human.out.find(AHRS_E2E_MODEL), std::string::npos) << human.out;
  const json info = doc_of(d.ctl({"--json", "info"}), "info");
  EXPECT_EQ(info["id"], o.serial);
  EXPECT_EQ(info["state"], "online");
  EXPECT_EQ(info["port"], board.link());
  EXPECT_EQ(info["firmware"], "0.1.0");
  EXPECT_EQ(info["info"]["serial"], o.serial);
  EXPECT_EQ(info["info"]["sensor_model"], AHRS_E2E_MODEL);
  EXPECT_EQ(info["info"]["protocol_version"], 1);
  EXPECT_EQ(info["info"]["sample_rate_hz"], 100);
  EXPECT_EQ(info["info"]["dataset_capacity"], 4096);
  EXPECT_NE(info["info"]["boot_id"], 0);
  EXPECT_EQ(info["calibration"]["state"], "none");

  constexpr int kSamples = AHRS_E2E_SAMPLES;
  const json s = doc_of(d.ctl({"--json", "stream", "--count", std::to_string(kSamples)}), "stream");
  EXPECT_EQ(s["received"], kSamples);
  EXPECT_EQ(s["lost_samples"], 0);
  EXPECT_EQ(s["gaps"], 0);
  EXPECT_EQ(s["out_of_order"], 0);
  EXPECT_EQ(s["dropped_by_daemon"], 0);
  EXPECT_EQ(s["link"]["lost_events"], 0);
  EXPECT_EQ(s["link"]["crc_errors"], 0);
  EXPECT_EQ(s["last_seq"].get<uint32_t>() - s["first_seq"].get<uint32_t>(), uint32_t{kSamples - 1});
  // Every sample one step after the last, 10 ms of device time apart: across the clock's first
  // 32-bit timer wrap (mps2: 0.67 s after boot) or its SysTick periods (stm32f405: every 1 ms)
  // without stepping back.
  const json& samples = s["samples"];
  ASSERT_EQ(samples.size(), size_t{kSamples});
  int mag_min = INT32_MAX, mag_max = INT32_MIN;
  for (size_t i = 0; i < samples.size(); ++i) {
    const int mx = samples[i]["mag"][0].get<int>();
    mag_min = std::min(mag_min, mx);
    mag_max = std::max(mag_max, mx);
    if (i == 0) continue;
    ASSERT_EQ(samples[i]["seq"].get<uint32_t>(), samples[i - 1]["seq"].get<uint32_t>() + 1) << i;
    ASSERT_EQ(samples[i]["t_us"].get<uint64_t>(), samples[i - 1]["t_us"].get<uint64_t>() + 10000) << i;
  }
  EXPECT_GT(mag_max - mag_min, 1000) << "the simulated board turns: its field changes";
  EXPECT_NEAR(s["device_seconds"].get<double>(), (kSamples - 1) / 100.0, 0.011);

  EXPECT_EQ(d.stop(), 0);
  EXPECT_EQ(board.stop(), 0) << board.messages();
}

// Generations reduced from the paper's 7500 for CI time; the full dataset, so collection, the
// download of 4096 samples and the replay are those of a real run.
constexpr int kGenerations = AHRS_E2E_GENERATIONS;
constexpr int kSeed = 20240607;

TEST(AHRS_E2E_SUITE, OnDeviceCalibrationVerifiesBitIdenticalAndSurvivesARestart) {
  TempDir dir("qemu-cal");
  const std::string nv = dir / "nv.bin";
  QemuOptions o = machine_options("CAL");
  o.seed = 3;
  o.nv = nv;
  auto board = std::make_unique<QemuBoard>(dir, "board", o);
  Daemon d(dir, {board->link()}, kDaemonArgs);
  const json before = doc_of(d.ctl({"--json", "info"}), "info");
  EXPECT_EQ(before["calibration"]["state"], "none");

  const CtlResult cal = d.ctl({"--json", "calibrate", "--on-device", "--seed", std::to_string(kSeed),
                               "--generations", std::to_string(kGenerations)},
                              300);
  const json c = doc_of(cal, "calibrate");
  EXPECT_EQ(c["status"], "ok");
  EXPECT_EQ(c["mode"], "device");
  EXPECT_EQ(c["result"]["seed"], kSeed);
  EXPECT_EQ(c["result"]["generations"], kGenerations);
  EXPECT_EQ(c["result"]["samples"], 4096);
  const json& genes = c["result"]["solution"];
  ASSERT_EQ(genes.size(), 9u) << c;
  EXPECT_NE(cal.err.find("fitting"), std::string::npos) << cal.err;

  const CtlResult ver = d.ctl({"--json", "verify"}, 300);
  ASSERT_EQ(ver.code, 0) << ver.err << ver.out;
  const json v = ver.doc();
  EXPECT_TRUE(v["identical"].get<bool>()) << v["differences"];
  EXPECT_TRUE(v["differences"].empty());
  EXPECT_EQ(v["run_id"], c["run_id"]);
  EXPECT_TRUE(v["dataset"]["matches_result"].get<bool>());
  EXPECT_EQ(v["dataset"]["count"], 4096);
  // The genes the Cortex-M4F computed are those calibrate printed, and the host's replay of its
  // dataset gives the same bits; so do the normalisation and the fitness.
  ASSERT_EQ(v["genes"].size(), 9u);
  for (size_t i = 0; i < 9; ++i) {
    const json& g = v["genes"][i];
    EXPECT_EQ(bits(g["board"]), bits(genes[i])) << g["name"];
    EXPECT_EQ(g["board_bits"], g["host_bits"]) << g["name"];
    EXPECT_TRUE(g["identical"].get<bool>()) << g["name"];
  }
  for (const char* part : {"normalisation", "fitness"}) {
    ASSERT_FALSE(v[part].empty()) << part;
    for (const json& f : v[part]) EXPECT_EQ(f["board_bits"], f["host_bits"]) << part << " " << f["name"];
  }
  // The GA's result is a real fit: at most 50% above the lm optimum of the same data.
  EXPECT_GE(v["reference"]["sse_excess_percent"].get<double>(), -1e-3);
  EXPECT_LT(v["reference"]["sse_excess_percent"].get<double>(), 50.0);

  const json st = doc_of(d.ctl({"--json", "store"}), "store");
  EXPECT_EQ(st["run_id"], c["run_id"]);
  const json stored = doc_of(d.ctl({"--json", "calibration"}), "calibration");
  EXPECT_EQ(stored["state"], "stored");
  EXPECT_EQ(stored["active_slot"], st["slot"]);
  expect_same_floats(stored["params"]["genes"], genes, "stored genes");

  // A power cycle: QEMU stops and boots again on the same NV file and the same link; the daemon
  // keeps running and takes the board back by itself.
  ASSERT_EQ(board->stop(), 0) << board->messages();
  const auto stack = board->stack_high_water();
  ASSERT_TRUE(stack.has_value()) << board->messages();
  EXPECT_LT(stack->first, stack->second) << "the GA's deepest stack stayed inside its region";
  ASSERT_EQ(fs::file_size(nv), 4096u);
  board = std::make_unique<QemuBoard>(dir, "board", o);
  ASSERT_TRUE(d.wait_online(o.serial, 60)) << "ahrsd did not take the restarted board back";

  const json after = doc_of(d.ctl({"--json", "info"}), "info after restart");
  EXPECT_NE(after["info"]["boot_id"], before["info"]["boot_id"]) << "a restarted board has a new boot id";
  EXPECT_EQ(after["calibration"]["state"], "stored");
  const json cal_after = doc_of(d.ctl({"--json", "calibration"}), "calibration after restart");
  EXPECT_EQ(cal_after["state"], "stored");
  EXPECT_EQ(cal_after["params"]["source"], "on_device_ga");
  EXPECT_EQ(cal_after["params"]["dataset_id"], c["dataset_id"]);
  expect_same_floats(cal_after["params"]["genes"], genes, "genes after restart");
  expect_same_floats(cal_after["params"]["centre"], stored["params"]["centre"], "centre");
  EXPECT_EQ(bits(cal_after["params"]["scale"]), bits(stored["params"]["scale"]));
  // And the board applies it to its heading output.
  const json h = doc_of(d.ctl({"--json", "heading", "--count", "5"}), "heading");
  EXPECT_EQ(h["received"], 5);
  EXPECT_TRUE(h["calibrated"].get<bool>());
  EXPECT_GE(doc_of(d.ctl({"--json", "boards"}), "boards")["boards"][0]["link"]["reboots"].get<int>(), 1);

  EXPECT_EQ(d.stop(), 0);
  EXPECT_EQ(board->stop(), 0) << board->messages();
}

}  // namespace
}  // namespace qemu_test
