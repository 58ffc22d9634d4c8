// The emulator's hardware layer without the firmware: fault specs and injection, the pty link,
// the NV file, the device clock, the truth file and the command line.
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "ahrs/physics/board.hpp"
#include "faults.hpp"
#include "link_uart.hpp"
#include "nmea_out.hpp"
#include "nv_file.hpp"
#include "options.hpp"
#include "pty.hpp"
#include "speed_clock.hpp"
#include "truth_file.hpp"

namespace fs = std::filesystem;
using namespace ahrs;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ahrs-emu-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::string& spec) {
  try {
    emu::parse_fault_spec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(EmuFaults, ParsesEveryItem) {
  const emu::FaultSpec f = emu::parse_fault_spec(
      "flip=0.001,drop=0.002,garbage=0.003,delay=0.004:50ms,hangup=30s,power-loss-store=2,"
      "power-loss-cal-start=3,wrong-result,dir=rx");
  EXPECT_DOUBLE_EQ(f.flip, 0.001);
  EXPECT_DOUBLE_EQ(f.drop, 0.002);
  EXPECT_DOUBLE_EQ(f.garbage, 0.003);
  EXPECT_DOUBLE_EQ(f.delay, 0.004);
  EXPECT_DOUBLE_EQ(f.delay_s, 0.05);
  EXPECT_DOUBLE_EQ(f.hangup_after_s, 30.0);
  EXPECT_DOUBLE_EQ(f.hangup_down_s, 1.0);
  EXPECT_EQ(f.power_loss_store, 2u);
  EXPECT_EQ(f.power_loss_cal_start, 3u);
  EXPECT_TRUE(f.wrong_result);
  EXPECT_TRUE(f.rx);
  EXPECT_FALSE(f.tx);
  const emu::FaultSpec h = emu::parse_fault_spec("hangup=1.5s:250ms");
  EXPECT_DOUBLE_EQ(h.hangup_after_s, 1.5);
  EXPECT_DOUBLE_EQ(h.hangup_down_s, 0.25);
  const emu::FaultSpec none = emu::parse_fault_spec("");
  EXPECT_FALSE(none.any_byte_fault());
  EXPECT_LT(none.hangup_after_s, 0.0);
  EXPECT_DOUBLE_EQ(emu::parse_duration("100us"), 1e-4);
}

TEST(EmuFaults, BadItemsAreNamed) {
  EXPECT_EQ(error_of("flip=2"), "fault item 'flip=2': rate must be a probability in [0, 1]");
  EXPECT_EQ(error_of("flip=0.1,drip=0.1"),
            "fault item 'drip=0.1': unknown fault (flip, drop, garbage, delay, hangup, dir, "
            "power-loss-store, power-loss-cal-start, wrong-result)");
  EXPECT_EQ(error_of("delay=0.1"), "fault item 'delay=0.1': expected delay=RATE:DURATION");
  EXPECT_EQ(error_of("hangup=30"),
            "fault item 'hangup=30': duration '30' needs a unit: us, ms or s");
  EXPECT_EQ(error_of("power-loss-store=0"),
            "fault item 'power-loss-store=0': expected a store number >= 1");
  EXPECT_EQ(error_of("power-loss-cal-start=1.5"),
            "fault item 'power-loss-cal-start=1.5': expected a run number >= 1");
  EXPECT_EQ(error_of("flip=abc"), "fault item 'flip=abc': not a number: abc");
  EXPECT_EQ(error_of("flip=0.1,,drop=0.1"), "fault item '': empty item");
  EXPECT_EQ(error_of("wrong-result=1"), "fault item 'wrong-result=1': takes no value");
}

TEST(EmuFaults, ChannelHitsAtTheStatedRatesDeterministically) {
  const emu::FaultSpec f = emu::parse_fault_spec("flip=0.01,drop=0.02,garbage=0.005,delay=0.001:1ms");
  emu::FaultChannel a(f, true, 7, 1), b(f, true, 7, 1), off(f, false, 7, 1);
  std::vector<uint8_t> out_a, out_b, out_off;
  const int n = 200000;
  int changed = 0;
  for (int i = 0; i < n; ++i) {
    const uint8_t byte = static_cast<uint8_t>(i * 31);
    const size_t before = out_a.size();
    a.pass(byte, out_a);
    b.pass(byte, out_b);
    off.pass(byte, out_off);
    if (out_a.size() == before + 1 && out_a.back() != byte) ++changed;
  }
  EXPECT_EQ(out_a, out_b);
  EXPECT_EQ(out_off.size(), size_t(n));
  const auto& c = a.counters();
  EXPECT_NEAR(double(c.flipped) / n, 0.01 * 0.98, 0.0015);
  EXPECT_NEAR(double(c.dropped) / n, 0.02, 0.002);
  EXPECT_NEAR(double(c.delays) / n, 0.001, 0.0003);
  EXPECT_NEAR(double(c.garbage) / n, 0.005 * 4.5, 0.004);  // 1-8 bytes per insertion
  EXPECT_EQ(c.bytes, uint64_t(n));
  EXPECT_EQ(out_a.size(), n - c.dropped + c.garbage);
  EXPECT_GE(changed, int(c.flipped * 0.9));  // a flip changes the byte (garbage may precede)
}

// A host on the slave side, as the daemon would open it.
int open_host(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  EXPECT_GE(fd, 0) << path;
  return fd;
}

std::vector<uint8_t> host_read(int fd, emu::LinkUart& uart, double now, size_t want) {
  std::vector<uint8_t> got;
  for (int i = 0; i < 200 && got.size() < want; ++i) {
    uart.service(now);
    uint8_t buf[256];
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r > 0) got.insert(got.end(), buf, buf + r);
    else std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return got;
}

std::vector<uint8_t> board_read(emu::LinkUart& uart, double now, size_t want) {
  std::vector<uint8_t> got;
  for (int i = 0; i < 200 && got.size() < want; ++i) {
    uart.service(now);
    uint8_t buf[256];
    const size_t r = uart.read(buf, sizeof buf);
    got.insert(got.end(), buf, buf + r);
    if (r == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return got;
}

TEST(EmuLink, CarriesBytesBothWaysInRawModeAndSurvivesTheHostReopening) {
  emu::Pty pty;
  pty.open();
  emu::LinkUart uart(pty, emu::FaultSpec{}, 1);
  int host = open_host(pty.slave_path());
  termios t{};
  ASSERT_EQ(tcgetattr(host, &t), 0);
  EXPECT_EQ(t.c_lflag & (ECHO | ICANON), 0u);  // raw: no echo, no line editing
  // Every byte value, including 0x00, CR, LF and ^C, passes unchanged.
  std::vector<uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[i] = uint8_t(i);
  ASSERT_EQ(::write(host, all.data(), all.size()), 256);
  EXPECT_EQ(board_read(uart, 0.0, 256), all);
  ASSERT_EQ(uart.write(all.data(), all.size()), 256u);
  EXPECT_EQ(host_read(host, uart, 0.0, 256), all);

  // The host goes away and comes back: the link carries on.
  ::close(host);
  for (int i = 0; i < 3; ++i) uart.service(0.0);
  host = open_host(pty.slave_path());
  const uint8_t hello[] = {1, 2, 3, 0};
  ASSERT_EQ(::write(host, hello, 4), 4);
  EXPECT_EQ(board_read(uart, 0.0, 4), std::vector<uint8_t>(hello, hello + 4));
  ::close(host);
}

TEST(EmuLink, DelayStallsTheQueueForItsDuration) {
  emu::Pty pty;
  pty.open();
  const emu::FaultSpec f = emu::parse_fault_spec("delay=1:50ms,dir=tx");
  emu::LinkUart uart(pty, f, 1);
  const int host = open_host(pty.slave_path());
  const uint8_t msg[] = {10, 20};
  uart.service(1.0);
  ASSERT_EQ(uart.write(msg, 2), 2u);
  // Each byte stalls 50 ms before it goes: nothing at t=1.0, the first byte at 1.05, both by 1.1.
  EXPECT_TRUE(host_read(host, uart, 1.0, 1).empty());
  EXPECT_FALSE(uart.wants_write());
  EXPECT_NEAR(uart.next_deadline(), 1.05, 1e-9);
  EXPECT_EQ(host_read(host, uart, 1.051, 1), std::vector<uint8_t>{10});
  EXPECT_TRUE(host_read(host, uart, 1.06, 1).empty());
  EXPECT_EQ(host_read(host, uart, 1.2, 1), std::vector<uint8_t>{20});
  ::close(host);
}

TEST(EmuLink, HangUpClosesThePtyAndReopensANewOne) {
  const fs::path dir = temp_dir("hangup");
  const std::string link = (dir / "board").string();
  emu::Pty pty;
  pty.open();
  emu::point_link(link, pty.slave_path());
  const std::string first = pty.slave_path();
  std::string reconnected;
  emu::LinkUart uart(pty, emu::parse_fault_spec("hangup=100ms:200ms"), 1,
                     [&](const std::string& p) {
                       reconnected = p;
                       emu::point_link(link, p);
                     });
  const int host = open_host(link);
  uart.service(0.05);
  EXPECT_GE(uart.fd(), 0);
  uart.service(0.15);
  EXPECT_EQ(uart.fd(), -1);
  EXPECT_EQ(uart.counters().hangups, 1u);
  // The host sees the hang-up.
  uint8_t b;
  EXPECT_LE(::read(host, &b, 1), 0);
  const uint8_t lost[] = {1, 2, 3};
  EXPECT_EQ(uart.write(lost, 3), 3u);  // accepted and lost, as on a cut wire
  uart.service(0.30);
  EXPECT_EQ(uart.fd(), -1);
  uart.service(0.36);
  ASSERT_GE(uart.fd(), 0);
  EXPECT_EQ(reconnected, pty.slave_path());
  EXPECT_EQ(fs::read_symlink(link).string(), pty.slave_path());
  ::close(host);
  // Once only.
  const int again = open_host(link);
  uart.service(10.0);
  EXPECT_GE(uart.fd(), 0);
  const uint8_t ok[] = {9};
  ASSERT_EQ(uart.write(ok, 1), 1u);
  EXPECT_EQ(host_read(again, uart, 10.0, 1), std::vector<uint8_t>{9});
  ::close(again);
  (void)first;
  fs::remove_all(dir);
}

TEST(EmuNv, FileIsCreatedErasedAndKeepsWhatWasWritten) {
  const fs::path dir = temp_dir("nv");
  const std::string path = (dir / "nv.bin").string();
  {
    emu::NvStore nv(path);
    EXPECT_EQ(nv.size(), emu::kNvSize);
    uint8_t buf[16];
    ASSERT_TRUE(nv.read(100, buf, 16));
    for (uint8_t b : buf) EXPECT_EQ(b, 0xFF);
    const uint8_t data[] = {1, 2, 3, 4, 5};
    ASSERT_TRUE(nv.write(200, data, 5));
    EXPECT_FALSE(nv.write(emu::kNvSize - 2, data, 5));  // past the end
    EXPECT_FALSE(nv.read(emu::kNvSize, buf, 1));
  }
  EXPECT_EQ(fs::file_size(path), emu::kNvSize);
  {
    emu::NvStore nv(path);
    uint8_t buf[5];
    ASSERT_TRUE(nv.read(200, buf, 5));
    EXPECT_EQ(buf[0], 1);
    EXPECT_EQ(buf[4], 5);
  }
  // A file of another size is refused, naming it.
  const std::string bad = (dir / "short.bin").string();
  std::ofstream(bad) << "xyz";
  try {
    emu::NvStore nv(bad);
    FAIL() << "accepted a 3-byte NV file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "NV file " + bad + ": has 3 bytes, expected 4096 (not an ahrs-emu NV file?)");
  }
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos);
  fs::remove_all(dir);
}

struct PowerCut {
  uint32_t store, wrote, asked;
};

TEST(EmuNv, PowerLossCutsTheNthStoreHalfWay) {
  const fs::path dir = temp_dir("power");
  const std::string path = (dir / "nv.bin").string();
  std::vector<uint8_t> first(100, 0x11), erase(100, 0xFF), second(100, 0x22);
  {
    emu::NvStore nv(path);
    nv.cut_power_at_store(2, [](uint32_t n, uint32_t w, uint32_t a) { throw PowerCut{n, w, a}; });
    ASSERT_TRUE(nv.write(0, first.data(), 100));    // store 1
    ASSERT_TRUE(nv.write(200, erase.data(), 100));  // an erase is not a store
    try {
      (void)nv.write(0, second.data(), 100);  // store 2: cut
      FAIL() << "the power-loss handler was not called";
    } catch (const PowerCut& c) {
      EXPECT_EQ(c.store, 2u);
      EXPECT_EQ(c.wrote, 50u);
      EXPECT_EQ(c.asked, 100u);
    }
    EXPECT_EQ(nv.stores(), 2u);
  }
  // What reached the file: the first half of store 2 over store 1.
  emu::NvStore nv(path);
  uint8_t buf[100];
  ASSERT_TRUE(nv.read(0, buf, 100));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(buf[i], i < 50 ? 0x22 : 0x11) << i;
  fs::remove_all(dir);
}

TEST(EmuClock, RunsAtSpeedAndPausesRatherThanJumping) {
  emu::SpeedClock slow(2.0);
  slow.tick();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const uint64_t t = slow.now_us();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(t, slow.turn_start_us() + std::min<uint64_t>(40000u, emu::kMaxStepUs));  // 2 × 20 ms
  EXPECT_LE(t, slow.turn_start_us() + uint64_t(2e6 * wall) + 1);
  EXPECT_LE(t, slow.turn_start_us() + emu::kMaxStepUs);
  EXPECT_GE(slow.now_us(), t);  // monotonic

  // 30 ms of wall time at ×100 would be 3 s: a loop turn that long moves device time only
  // kMaxStepUs, and the rest is counted as slip.
  emu::SpeedClock fast(100.0);
  fast.tick();
  const uint64_t start = fast.turn_start_us();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const uint64_t capped = fast.now_us();
  EXPECT_EQ(capped, start + emu::kMaxStepUs);
  EXPECT_GE(fast.slipped_us(), 3000000u - emu::kMaxStepUs - start);
  // The next turn carries on from there: no jump to catch up with the lost time.
  fast.tick();
  EXPECT_EQ(fast.turn_start_us(), capped);
  std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(fast.now_us(), capped + emu::kMaxStepUs);  // 1 ms × 100 reaches the cap again
}

TEST(EmuTruth, CorrectionUndoesTheDistortion) {
  physics::PhysicsConfig paper{}, rouv{};
  ASSERT_EQ(physics::physics_preset("paper", physics::EarthField{}, paper),
            physics::ConfigError::ok);
  ASSERT_EQ(physics::physics_preset("rouv", physics::EarthField{}, rouv), physics::ConfigError::ok);
  const emu::BoardIdentity id{"EMU7", 100, 20.0};
  // The paper's preset: K = I/6 and bias = 5/12 in normalised units.
  const auto p = emu::truth_json(paper, 3, id);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(p["correction_normalised"]["bias"][i].get<double>(), 5.0 / 12.0, 1e-15);
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(p["correction_normalised"]["K"][i][j].get<double>(), i == j ? 1.0 / 6.0 : 0.0,
                  1e-15);
  }
  EXPECT_EQ(p["field"]["unit"], "uT");
  EXPECT_EQ(p["field"]["inclination"], 70.0);
  EXPECT_EQ(p["preset"], "paper");
  EXPECT_EQ(p["seed"], 3);

  // rouv: |D - K·D - bias| = 1 for the noise-free field the physics produces, in µT.
  const auto r = emu::truth_json(rouv, 3, id);
  physics::PhysicsConfig quiet = rouv;
  physics::SimulatedBoard board(quiet, 1);
  double K[3][3], b[3];
  for (int i = 0; i < 3; ++i) {
    b[i] = r["correction"]["bias"][i].get<double>();
    for (int j = 0; j < 3; ++j) K[i][j] = r["correction"]["K"][i][j].get<double>();
  }
  for (uint64_t t = 0; t < 40000000; t += 1000000) {
    const physics::BoardTruth tr = board.truth(t);
    const double D[3] = {tr.mag_ut.x, tr.mag_ut.y, tr.mag_ut.z};
    double sq = 0;
    for (int i = 0; i < 3; ++i) {
      double c = D[i] - b[i];
      for (int j = 0; j < 3; ++j) c -= K[i][j] * D[j];
      sq += c * c;
    }
    // The physics computes in float: 1e-6 relative of ~200 µT, over 50 µT.
    EXPECT_NEAR(std::sqrt(sq), 1.0, 1e-5);
  }
  EXPECT_EQ(r["distortion"]["bias"][0].get<double>(), -125.0);
  EXPECT_EQ(r["distortion"]["K"][0][0].get<double>(), 0.22);
  EXPECT_EQ(r["noise_sigma"].get<double>(), 0.8);
  EXPECT_EQ(r["distortion"]["scale"].get<double>(), 50.0);
  EXPECT_EQ(r["attitude"]["envelope_deg"].get<double>(), 180.0);
}

TEST(EmuTruth, WrittenAtomically) {
  const fs::path dir = temp_dir("truth");
  const std::string path = (dir / "truth.json").string();
  emu::write_atomic(path, "{\"a\": 1}\n");
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(path))["a"], 1);
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(emu::write_atomic((dir / "missing" / "t.json").string(), "{}"), std::runtime_error);
  fs::remove_all(dir);
}

unsigned xor_of(const std::string& s) {
  unsigned x = 0;
  for (char c : s) x ^= static_cast<unsigned char>(c);
  return x;
}

// "$BODY*hh\r\n" with hh the XOR of BODY.
void expect_sentence(const std::string& got, const std::string& body) {
  char sum[3];
  std::snprintf(sum, sizeof sum, "%02X", xor_of(body));
  EXPECT_EQ(got, "$" + body + "*" + sum + "\r\n");
}

TEST(EmuNmea, SentencesCarryTheHeadingAndAValidChecksum) {
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdm, 123.44, 0.0), "HCHDM,123.4,M");
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdm, -0.04, 0.0), "HCHDM,0.0,M");
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdm, 359.97, 0.0), "HCHDM,0.0,M");
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdm, 725.0, 0.0), "HCHDM,5.0,M");
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdg, 80.0, -3.5), "HCHDG,80.0,0.0,E,3.5,W");
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdg, 80.0, 2.0), "HCHDG,80.0,0.0,E,2.0,E");
  // HDT is true heading: magnetic + declination.
  expect_sentence(emu::nmea_sentence(emu::NmeaSentence::hdt, 358.0, 4.0), "HEHDT,2.0,T");
  // One checksum worked out by hand, not by the XOR above: H^E^H^D^T^,^2^7^1^.^1^,^T = 0x2A.
  EXPECT_EQ(emu::nmea_sentence(emu::NmeaSentence::hdt, 271.1, 0.0), "$HEHDT,271.1,T*2A\r\n");
}

int parse(std::vector<std::string> args, emu::EmuOptions& o) {
  args.insert(args.begin(), "ahrs-emu");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return emu::parse_options(int(argv.size()), argv.data(), o);
}

TEST(EmuOptions, BuildThePhysicsAndRefuseBadValues) {
  emu::EmuOptions o;
  ASSERT_EQ(parse({"--preset", "paper", "--envelope", "30", "--mount-yaw", "2", "--speed", "20",
                   "--fault", "flip=0.001,drop=0.001"},
                  o),
            -1);
  EXPECT_STREQ(o.physics.preset, "paper");
  EXPECT_EQ(o.physics.manoeuvre.envelope_deg, 30.0f);
  EXPECT_EQ(o.physics.mount_yaw_deg, 2.0f);
  EXPECT_DOUBLE_EQ(o.faults.flip, 0.001);
  emu::EmuOptions d;
  ASSERT_EQ(parse({}, d), -1);
  EXPECT_STREQ(d.physics.preset, "rouv");
  EXPECT_EQ(d.physics.manoeuvre.envelope_deg, 180.0f);
  EXPECT_EQ(d.physics.mag.full_scale, 400.0f);

  testing::internal::CaptureStderr();
  emu::EmuOptions bad;
  EXPECT_EQ(parse({"--preset", "tumble"}, bad), 2);
  EXPECT_EQ(parse({"--envelope", "0"}, bad), 2);
  EXPECT_EQ(parse({"--fault", "flip=7"}, bad), 2);
  EXPECT_EQ(parse({"--fault", "hangup=1s"}, bad), 2);
  EXPECT_EQ(parse({"--serial", ""}, bad), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--preset"), std::string::npos) << err;
  EXPECT_NE(err.find("fault item 'flip=7'"), std::string::npos) << err;
  EXPECT_NE(err.find("hangup needs --link"), std::string::npos) << err;
}


// A truth file fed back with --distortion simulates the same board: same K, bias and field
// strength, whatever preset supplies the rest; a bad file is refused with one line naming it and
// the field.
TEST(EmuOptions, DistortionFileRoundTripsTheTruthFile) {
  const fs::path dir = temp_dir("distortion");
  const emu::BoardIdentity id{"EMU0001", 100, 1.0};
  emu::EmuOptions rouv;
  ASSERT_EQ(parse({"--preset", "rouv", "--field", "47.5"}, rouv), -1);
  const auto truth = emu::truth_json(rouv.physics, 1, id);
  const std::string path = (dir / "truth.json").string();
  emu::write_atomic(path, truth.dump(2));

  emu::EmuOptions fed;
  ASSERT_EQ(parse({"--preset", "paper", "--distortion", path}, fed), -1);
  const auto again = emu::truth_json(fed.physics, 1, id);
  EXPECT_EQ(again["distortion"], truth["distortion"]);
  EXPECT_EQ(again["field"]["strength"], 47.5);
  EXPECT_STREQ(fed.physics.preset, "paper");  // the rest (noise, sensor) is the preset's

  // The distortion object alone; --field overrides scale but keeps K and bias (µT).
  const std::string bare = (dir / "bare.json").string();
  emu::write_atomic(bare, truth["distortion"].dump());
  emu::EmuOptions other;
  ASSERT_EQ(parse({"--distortion", bare, "--field", "30"}, other), -1);
  const auto o2 = emu::truth_json(other.physics, 1, id);
  EXPECT_EQ(o2["distortion"]["K"], truth["distortion"]["K"]);
  EXPECT_EQ(o2["distortion"]["bias"], truth["distortion"]["bias"]);
  EXPECT_EQ(o2["distortion"]["scale"], 30.0);

  struct Bad {
    std::string text, field;
  };
  const std::vector<Bad> bad = {
      {"{not json", "not JSON"},
      {"[1,2]", "not a JSON object"},
      {R"({"K":[[0,0,0],[0,0,0],[0,0,0]],"bias":[1,2,3]})", "distortion.scale: missing"},
      {R"({"K":[[0,0.1,0],[0,0,0],[0,0,0]],"bias":[1,2,3],"scale":50})", "distortion.K[0][1]"},
      {R"({"K":[[0,0,0],[0,-1.5,0],[0,0,0]],"bias":[1,2,3],"scale":50})", "distortion.K[1][1]"},
      {R"({"K":[[0,0,0],[0,0,0]],"bias":[1,2,3],"scale":50})", "distortion.K: not a 3x3"},
      {R"({"K":[[0,0,0],[0,0,0],[0,0,0]],"bias":[1,2],"scale":50})", "distortion.bias"},
      {R"({"K":[[0,0,0],[0,0,0],[0,0,0]],"bias":[1,"x",3],"scale":50})", "distortion.bias[1]"},
      {R"({"distortion":{"K":[[0,0,0],[0,0,0],[0,0,0]],"bias":[1,2,3],"scale":-5}})",
       "distortion.scale"},
  };
  for (std::size_t n = 0; n < bad.size(); ++n) {
    const std::string f = (dir / ("bad" + std::to_string(n) + ".json")).string();
    emu::write_atomic(f, bad[n].text);
    testing::internal::CaptureStderr();
    emu::EmuOptions o;
    EXPECT_EQ(parse({"--distortion", f}, o), 2) << bad[n].text;
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("--distortion " + f + ": "), std::string::npos) << err;
    EXPECT_NE(err.find(bad[n].field), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  testing::internal::CaptureStderr();
  emu::EmuOptions o;
  EXPECT_EQ(parse({"--distortion", (dir / "missing.json").string()}, o), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("missing.json: cannot open"), std::string::npos) << err;
  fs::remove_all(dir);
}

// --location simulates WMM2025's field there: NOAA's test point at 80° N 0° E, 2025.0.
TEST(EmuOptions, LocationSimulatesTheWorldMagneticModelsField) {
  emu::EmuOptions o;
  ASSERT_EQ(parse({"--location", "80,0", "--date", "2025.0"}, o), -1);
  EXPECT_NEAR(o.physics.field.strength_ut, 55.1785f, 1e-4f);
  EXPECT_NEAR(o.physics.field.inclination_deg, 83.21f, 0.005f);
  EXPECT_NEAR(o.physics.field.declination_deg, 1.28f, 0.005f);
  EXPECT_NEAR(o.declination_deg, 1.28f, 0.005f);  // the NMEA compass's true heading too
  emu::EmuOptions h;
  ASSERT_EQ(parse({"--location", "-80,240,100000", "--date", "2025.0"}, h), -1);
  EXPECT_NEAR(h.physics.field.strength_ut, 52.035f, 1e-4f);

  testing::internal::CaptureStderr();
  emu::EmuOptions bad;
  EXPECT_EQ(parse({"--location", "80,0", "--field", "50"}, bad), 2);
  EXPECT_EQ(parse({"--location", "80"}, bad), 2);
  EXPECT_EQ(parse({"--location", "80,0", "--date", "2031-01-01"}, bad), 2);
  EXPECT_EQ(parse({"--date", "2026.0"}, bad), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("expected LAT,LON[,HEIGHT]"), std::string::npos) << err;
  EXPECT_NE(err.find("outside WMM-2025's validity"), std::string::npos) << err;
}

}  // namespace
