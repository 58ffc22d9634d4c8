// ahrs-emu end to end over its pty, with the test client of emu_client.hpp: every test starts
// its own emulator on a temporary --link path and the EmuProcess destructor kills it, also when
// the test fails.
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "ahrs/app/cal_job.hpp"
#include "e2e_support.hpp"
#include "emu_client.hpp"

namespace fs = std::filesystem;
namespace core = ahrs::core;
using namespace emu_test;

namespace {

TEST(EmuE2E, InfoAndPing) {
  TempDir dir("info");
  EmuProcess emu({"--link", dir / "board", "--serial", "EMU-E2E-1", "--speed", "10"});
  EXPECT_EQ(fs::read_symlink(dir / "board").string(), emu.pty());
  Client c(dir / "board");
  const proto::Info info = c.hello();
  EXPECT_STREQ(info.serial, "EMU-E2E-1");
  EXPECT_STREQ(info.sensor_model, "emu-rouv");
  EXPECT_EQ(info.protocol_version, proto::kProtocolVersion);
  EXPECT_EQ(info.mag_scale, 0.015f);
  EXPECT_EQ(info.mag_full_scale, 400.0f);
  EXPECT_EQ(info.acc_scale, 1.0f / 8192.0f);
  EXPECT_EQ(info.gyro_scale, 1.0f / 64.0f);
  EXPECT_EQ(info.sample_rate_hz, 100);
  EXPECT_EQ(info.dataset_capacity, 4096);
  EXPECT_NE(info.capabilities & proto::capability::turntable, 0u);
  EXPECT_EQ(info.cal_state, proto::CalState::none);
  EXPECT_NE(info.boot_id, 0u);
  proto::PingReply a, b;
  proto::Nack n;
  const auto sent = std::chrono::steady_clock::now();
  ASSERT_TRUE(c.call(proto::Ping{}, a, n));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(c.call(proto::Ping{}, b, n));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  // Device time runs at most 10 times faster than wall time, and pauses (at 50 ms of device
  // time per loop turn, the firmware's bound on a turn) rather than jumps when the machine is
  // busy, so over 0.1 s of wall time, at least one turn, it moves between 50 ms and 10 × the
  // wall time that passed.
  EXPECT_GE(b.device_time_us - a.device_time_us, ahrs::app::kMaxTurnUs);
  EXPECT_LE(b.device_time_us - a.device_time_us, uint64_t(wall * 10e6) + 1000);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, Streams1000SamplesWithoutAGap) {
  TempDir dir("stream");
  EmuProcess emu({"--link", dir / "board", "--speed", "10", "--preset", "clean"});
  Client c(dir / "board");
  c.hello();
  proto::RawStream on;
  on.enable = true;
  c.command(on);
  proto::RawSample first, prev, s;
  ASSERT_TRUE(c.wait_event(first, 5.0));
  prev = first;
  for (int i = 1; i < 1000; ++i) {
    ASSERT_TRUE(c.wait_event(s, 5.0)) << "sample " << i;
    ASSERT_EQ(s.sequence, prev.sequence + 1) << "gap after " << prev.sequence;
    ASSERT_EQ(s.device_time_us - prev.device_time_us, 10000u);  // 100 Hz, device time
    // A still reading of the clean board: gravity 1 g, field 50 µT (no distortion).
    const double acc = std::sqrt(double(s.acc[0]) * s.acc[0] + double(s.acc[1]) * s.acc[1] +
                                 double(s.acc[2]) * s.acc[2]) * s.acc_scale;
    const double mag = std::sqrt(double(s.mag[0]) * s.mag[0] + double(s.mag[1]) * s.mag[1] +
                                 double(s.mag[2]) * s.mag[2]) * s.mag_scale;
    EXPECT_NEAR(acc, 1.0, 0.01);
    EXPECT_NEAR(mag, 50.0, 0.5);
    prev = s;
  }
  EXPECT_EQ(c.stats().event_gaps, 0u);
  on.enable = false;
  c.command(on);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, RateOptionSetsTheBootSampleRate) {
  TempDir dir("rate");
  EmuProcess emu({"--link", dir / "board", "--speed", "10", "--rate", "50"});
  Client c(dir / "board");
  EXPECT_EQ(c.hello().sample_rate_hz, 50);
  proto::RawStream on;
  on.enable = true;
  c.command(on);
  proto::RawSample a, b;
  ASSERT_TRUE(c.wait_event(a, 5.0));
  ASSERT_TRUE(c.wait_event(b, 5.0));
  EXPECT_EQ(b.sequence, a.sequence + 1);
  EXPECT_EQ(b.device_time_us - a.device_time_us, 20000u);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, OnDeviceCalibrationOnRouvMatchesTheTruthAndReplaysBitForBit) {
  TempDir dir("calibrate");
  EmuProcess emu({"--link", dir / "board", "--speed", "20", "--preset", "rouv", "--truth",
                  dir / "truth.json", "--seed", "3"});
  const nlohmann::json truth = read_json(dir / "truth.json");
  Client c(dir / "board");
  c.hello();
  const uint32_t id = c.command(cal_start());
  ASSERT_NE(id, 0u);
  const proto::CalResult r = wait_result(c, id, 300.0);
  ASSERT_EQ(r.status, proto::ErrorCode::ok) << proto::error_code_text(r.status);
  EXPECT_EQ(r.generations, 7500u);
  EXPECT_EQ(r.dataset_count, 4096);
  EXPECT_LT(r.rms, 0.03f);
  const double err = direction_error_rms(truth, r);
  std::printf("rouv full sphere, paper GA: corrected field direction %.3f deg RMS from the truth\n",
              err);
  EXPECT_LT(err, 0.5);

  // The dataset the board used, downloaded: its CRC matches the result's.
  Download d;
  download(c, d);
  ASSERT_FALSE(testing::Test::HasFatalFailure());
  EXPECT_EQ(d.info.dataset_id, id);
  EXPECT_EQ(d.info.count, 4096);
  EXPECT_EQ(d.info.crc, r.dataset_crc);
  EXPECT_EQ(d.crc, r.dataset_crc);
  // The host replay: normalisation, genes and fitness bit for bit.
  const Replay h = replay(d);
  ASSERT_EQ(h.status, core::Status::ok);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(h.norm.centre[i], r.centre[i])) << i;
  EXPECT_TRUE(same_bits(h.norm.scale, r.scale));
  for (int i = 0; i < 9; ++i)
    EXPECT_TRUE(same_bits(h.result.genes.s[i], r.genes[i]))
        << "gene " << i << ": host " << h.result.genes.s[i] << " board " << r.genes[i];
  EXPECT_TRUE(same_bits(h.result.fitness.sse, r.sse));
  EXPECT_TRUE(same_bits(h.result.fitness.rms, r.rms));
  EXPECT_TRUE(same_bits(h.result.fitness.mean_abs, r.mean_abs));

  // And it is what the board now applies.
  proto::CalStateReply st;
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
  EXPECT_EQ(st.state, proto::CalState::active);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(same_bits(st.params.genes[i], r.genes[i])) << i;
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, WrongResultFaultChangesOneGeneAfterTheRun) {
  TempDir dir("wrong");
  EmuProcess emu({"--link", dir / "board", "--speed", "20", "--fault", "wrong-result"});
  Client c(dir / "board");
  c.hello();
  const uint32_t id = c.command(cal_start(1024, 400));
  const proto::CalResult r = wait_result(c, id, 120.0);
  ASSERT_EQ(r.status, proto::ErrorCode::ok) << proto::error_code_text(r.status);
  Download d;
  download(c, d);
  ASSERT_FALSE(testing::Test::HasFatalFailure());
  EXPECT_EQ(d.crc, r.dataset_crc);  // the dataset itself is intact
  const Replay h = replay(d);
  ASSERT_EQ(h.status, core::Status::ok);
  int differ = 0;
  for (int i = 0; i < 9; ++i) differ += !same_bits(h.result.genes.s[i], r.genes[i]);
  EXPECT_EQ(differ, 1);
  EXPECT_FALSE(same_bits(h.result.genes.s[core::kDx0], r.genes[core::kDx0]));
  EXPECT_NEAR(r.genes[core::kDx0] - h.result.genes.s[core::kDx0], 0.004f, 1e-6f);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, EveryCommandSurvivesFlipsAndDropsAtOneIn1000Bytes) {
  TempDir dir("faults");
  EmuProcess emu({"--link", dir / "board", "--speed", "20", "--seed", "11", "--fault",
                  "flip=0.001,drop=0.001"});
  Client c(dir / "board");
  const proto::Info info = c.hello();
  EXPECT_STREQ(info.serial, "EMU0001");
  proto::Nack n;
  for (int i = 0; i < 20; ++i) {
    proto::PingReply p;
    ASSERT_TRUE(c.call(proto::Ping{}, p, n));
  }
  proto::SetSampleRate rate;
  rate.rate_hz = 100;
  EXPECT_EQ(c.command(rate), 100u);
  // Streams: events may be lost on this link, but none that arrives is corrupt.
  proto::RawStream on;
  on.enable = true;
  c.command(on);
  proto::RawSample s;
  uint32_t last = 0;
  for (int i = 0; i < 300; ++i) {
    ASSERT_TRUE(c.wait_event(s, 5.0));
    EXPECT_EQ(s.mag_scale, 0.015f);
    EXPECT_EQ(s.acc_scale, 1.0f / 8192.0f);
    EXPECT_GT(s.sequence, last);
    last = s.sequence;
  }
  on.enable = false;
  c.command(on);
  proto::HeadingStream hs;
  hs.enable = true;
  c.command(hs);
  proto::HeadingSample h;
  ASSERT_TRUE(c.wait_event(h, 5.0));
  EXPECT_FALSE(h.calibrated);
  hs.enable = false;
  c.command(hs);
  proto::Turntable table;
  table.heading_deg = 90;
  c.command(table);
  table.mode = proto::TurntableMode::resume_manoeuvre;
  c.command(table);

  // A calibration run, its dataset downloaded under faults and replayed bit for bit: no
  // corrupted value was accepted anywhere on the way.
  // 12 s of the manoeuvre: more than one pitch period (9.1 s), so the coverage gate passes.
  const uint32_t id = c.command(cal_start(1200, 300));
  const proto::CalResult r = wait_result(c, id, 120.0);
  ASSERT_EQ(r.status, proto::ErrorCode::ok) << proto::error_code_text(r.status);
  proto::CalResult again;
  ASSERT_TRUE(c.call(proto::CalResultGet{}, again, n));
  EXPECT_EQ(std::memcmp(again.genes, r.genes, sizeof r.genes), 0);
  Download d;
  download(c, d);
  ASSERT_FALSE(testing::Test::HasFatalFailure());
  EXPECT_EQ(d.crc, r.dataset_crc);
  const Replay rep = replay(d);
  ASSERT_EQ(rep.status, core::Status::ok);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(same_bits(rep.result.genes.s[i], r.genes[i])) << i;
  proto::CalStored stored;
  ASSERT_TRUE(c.call(proto::CalStore{}, stored, n)) << proto::error_code_text(n.code);
  proto::CalStateReply st;
  ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
  EXPECT_EQ(st.state, proto::CalState::stored);
  EXPECT_EQ(st.slots[stored.slot].state, proto::SlotState::valid);
  c.command(proto::CalErase{});
  ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
  EXPECT_EQ(st.state, proto::CalState::active);

  // The faults did happen, and were recovered from.
  std::printf("faulty link: %u requests, %u retries, %u offline recoveries, %u CRC errors, "
              "%u event gaps\n",
              c.stats().requests, c.stats().retries, c.stats().offline, c.decoder().crc_errors,
              c.stats().event_gaps);
  EXPECT_GT(c.stats().retries, 0u);
  EXPECT_GT(c.decoder().crc_errors + c.decoder().short_frames, 0u);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, SigtermAndSigintExitZeroAndRemoveTheLink) {
  for (int sig : {SIGTERM, SIGINT}) {
    TempDir dir("signal");
    EmuProcess emu({"--link", dir / "board", "--speed", "5"});
    Client c(dir / "board");
    c.hello();
    EXPECT_EQ(emu.stop(sig), 0) << emu.stderr_text();
    EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "board")));
  }
}

TEST(EmuE2E, HostClosingAndReopeningThePortIsHarmless) {
  TempDir dir("reopen");
  EmuProcess emu({"--link", dir / "board", "--speed", "10"});
  {
    Client c(dir / "board");
    c.hello();
    proto::RawStream on;
    on.enable = true;
    c.command(on);  // left running: the board keeps sending while nobody reads
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (int i = 0; i < 3; ++i) {
    Client c(dir / "board");
    c.hello();  // stale bytes in the tty buffer are skipped by the decoder
    proto::PingReply p;
    proto::Nack n;
    ASSERT_TRUE(c.call(proto::Ping{}, p, n));
  }
  // SIGTERM while the GA runs (the loop never sleeps then) still shuts down cleanly.
  Client c(dir / "board");
  c.hello();
  c.command(cal_start(256, 200000));
  proto::CalProgress p;
  do {
    ASSERT_TRUE(c.wait_event(p, 10.0)) << "no progress";
  } while (p.phase != proto::CalPhase::fitting);
  EXPECT_EQ(emu.stop(SIGTERM, 5.0), 0);
}

TEST(EmuE2E, BadOptionsFailWithOneLine) {
  TempDir dir("bad");
  std::ofstream(dir / "nv.bin") << "short";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--preset", "tumble"},
           {"--fault", "flip=2"},
           {"--nv", dir / "nv.bin"},
           {"--truth", dir / "missing/truth.json"}}) {
    try {
      EmuProcess emu(args);
      ADD_FAILURE() << "ahrs-emu started with " << args[0] << " " << args[1];
    } catch (const ClientError& e) {
      const std::string msg = e.what();
      const std::string err = msg.substr(msg.find("stderr: ") + 8);
      EXPECT_EQ(err.rfind("ahrs-emu: ", 0), 0u) << err;
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "missing"));
}

TEST(EmuE2E, HangUpFaultClosesThePortAndComesBackOnTheLink) {
  TempDir dir("hangup");
  EmuProcess emu({"--link", dir / "board", "--speed", "5", "--fault", "hangup=1s:500ms"});
  Client c(dir / "board");
  const proto::Info before = c.hello();
  proto::PingReply p;
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::Ping{}, p, n));
  for (int i = 0; i < 300 && !c.hung_up(); ++i) c.pump(0.01);
  ASSERT_TRUE(c.hung_up()) << "no hang-up seen";
  // The link returns on a new pty, which the host finds through the --link path (the host's
  // link closed its end at the hang-up, so the new pty may reuse the old one's number); the
  // board did not reboot.
  c.reopen();
  const proto::Info after = c.hello();
  EXPECT_EQ(after.boot_id, before.boot_id);
  ASSERT_TRUE(c.call(proto::Ping{}, p, n));
  EXPECT_TRUE(fs::exists(fs::read_symlink(dir / "board")));
  EXPECT_EQ(emu.stop(SIGTERM), 0);
  EXPECT_NE(emu.stderr_text().find("hang-ups 1;"), std::string::npos) << emu.stderr_text();
}

proto::CalParams params(float dx0) {
  proto::CalParams p;
  p.source = proto::CalSource::host_upload;
  p.method = proto::FitMethod::lm;
  p.genes[0] = dx0;
  p.genes[3] = 0.05f;
  p.centre[0] = -8000.0f;
  p.centre[1] = 2000.0f;
  p.centre[2] = -2600.0f;
  p.scale = 4000.0f;
  p.rms = 0.02f;
  return p;
}

TEST(EmuE2E, PowerLossDuringAStoreKeepsThePreviousCalibration) {
  TempDir dir("power");
  {
    EmuProcess emu({"--link", dir / "board", "--speed", "5", "--nv", dir / "nv.bin", "--fault",
                    "power-loss-store=2"});
    Client c(dir / "board");
    c.hello();
    c.command(proto::CalSet{params(0.01f)});
    proto::CalStored stored;
    proto::Nack n;
    ASSERT_TRUE(c.call(proto::CalStore{}, stored, n));  // store 1
    c.command(proto::CalSet{params(0.02f)});
    // Store 2: the power fails half-way, the board never answers (the link's resends reach
    // nobody: the emulator has exited).
    c.recover_offline = false;
    EXPECT_THROW(c.call(proto::CalStore{}, stored, n), ClientError);
    EXPECT_EQ(emu.wait(10.0), 3);
    EXPECT_NE(emu.stderr_text().find("power lost during store 2"), std::string::npos)
        << emu.stderr_text();
  }
  EXPECT_EQ(fs::file_size(dir / "nv.bin"), 4096u);
  // Power back on: the first calibration is active and stored, the half-written slot corrupt.
  EmuProcess emu({"--link", dir / "board", "--speed", "5", "--nv", dir / "nv.bin"});
  Client c(dir / "board");
  const proto::Info info = c.hello();
  EXPECT_EQ(info.cal_state, proto::CalState::stored);
  int valid = 0, corrupt = 0;
  for (const auto& s : info.slots) {
    valid += s.state == proto::SlotState::valid;
    corrupt += s.state == proto::SlotState::corrupt;
  }
  EXPECT_EQ(valid, 1);
  EXPECT_EQ(corrupt, 1);
  proto::CalStateReply st;
  proto::Nack n;
  ASSERT_TRUE(c.call(proto::CalGet{}, st, n));
  EXPECT_EQ(st.params.genes[0], 0.01f);
  EXPECT_EQ(st.params.scale, 4000.0f);
  EXPECT_EQ(emu.stop(SIGTERM), 0);
}

TEST(EmuE2E, TurntableHoldsTheCommandedHeadingPlusTheMountYaw) {
  TempDir dir("turntable");
  EmuProcess emu({"--link", dir / "board", "--speed", "10", "--preset", "clean", "--mount-yaw",
                  "2", "--nmea-link", dir / "compass"});
  Client c(dir / "board");
  c.hello();
  proto::Turntable t;
  t.mode = proto::TurntableMode::hold;
  t.heading_deg = 123.0f;
  c.command(t);
  proto::HeadingStream hs;
  hs.enable = true;
  c.command(hs);
  proto::HeadingSample h;
  ASSERT_TRUE(c.wait_event(h, 5.0));
  const uint64_t t0 = h.device_time_us;
  // The slew takes at most about 10 s and the settling 2 s of device time; then average 1 s.
  double sum = 0, rate = 0;
  int count = 0;
  while (true) {
    ASSERT_TRUE(c.wait_event(h, 5.0));
    if (h.device_time_us < t0 + 14000000) continue;
    sum += h.heading_deg;
    rate = std::fmax(rate, h.gyro_rate_dps);
    if (++count == 100) break;
  }
  EXPECT_NEAR(sum / count, 125.0, 0.1);
  EXPECT_LT(rate, 0.5);
  // The reference compass on the mount reads the commanded heading, without the mount yaw.
  const std::vector<std::string> lines = read_lines(dir / "compass", 5, 5.0);
  ASSERT_EQ(lines.size(), 5u);
  for (const std::string& l : lines) {
    ASSERT_EQ(l.rfind("$HCHDM,", 0), 0u) << l;
    const size_t star = l.find('*');
    ASSERT_NE(star, std::string::npos) << l;
    unsigned x = 0;
    for (size_t i = 1; i < star; ++i) x ^= static_cast<unsigned char>(l[i]);
    EXPECT_EQ(std::stoul(l.substr(star + 1), nullptr, 16), x) << l;
    EXPECT_EQ(l.substr(7, star - 7), "123.0,M") << l;
  }
  EXPECT_EQ(emu.stop(SIGTERM), 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir / "compass")));
}

}  // namespace
