// The Cortex-M4F image under QEMU (scripts/run-qemu), end to end over its pty with the protocol
// client of bench/onboard: info, a gap-free stream, an on-device calibration whose downloaded
// dataset the host replays bit for bit (daemon/fastga), the store, and the calibration still
// active after QEMU restarts with the same NV file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "board_link.hpp"
#include "qemu_process.hpp"
#include "replay.hpp"

namespace {

namespace fs = std::filesystem;
using namespace onboard;

QemuPaths paths() { return {AHRS_RUN_QEMU, AHRS_FIRMWARE_ELF}; }

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/qemu-e2e-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
};

// The test shares a busy machine with QEMU: a reply may come late. Retries are safe (the board
// answers a repeated request from its reply cache), so allow 5 s instead of 0.8 s.
void be_patient(BoardLink& link) {
  link.reply_timeout_s = 0.5;
  link.max_retries = 10;
}

uint64_t ping(BoardLink& link) {
  return link.get<proto::Ping, proto::PingReply>(proto::Ping{}).device_time_us;
}

// With --realtime (-icount sleep=on) the idle board's device time follows the wall clock, as a
// real board's does, so the 1000 samples take 10 s and a busy test machine can delay the reader
// by seconds without losing one (without it, device time runs about 100x ahead while idle).
TEST(QemuBoard, InfoAndGapFreeStream) {
  QemuBoard board(paths(), {"--serial", "QEMU-E2E", "--seed", "7", "--realtime"});
  BoardLink link(board.pty());
  be_patient(link);
  const proto::Info info = link.hello();
  EXPECT_EQ(info.protocol_version, 1);
  EXPECT_EQ(info.firmware_major, 0);
  EXPECT_EQ(info.firmware_minor, 1);
  EXPECT_NE(info.boot_id, 0u);
  EXPECT_STREQ(info.serial, "QEMU-E2E");
  EXPECT_STREQ(info.sensor_model, "emu-rouv");
  EXPECT_EQ(info.sample_rate_hz, 100);
  EXPECT_EQ(info.dataset_capacity, 4096);
  EXPECT_EQ(info.cal_state, proto::CalState::none);
  EXPECT_GT(info.mag_scale, 0.0f);

  const uint64_t t0 = ping(link);
  proto::RawStream on;
  on.enable = true;
  on.divider = 1;
  link.command(on);
  proto::RawSample first{}, prev{};
  int16_t mag_min = INT16_MAX, mag_max = INT16_MIN;
  constexpr int kSamples = 1000;
  for (int i = 0; i < kSamples; ++i) {
    proto::RawSample s;
    ASSERT_TRUE(link.wait_event(s, 30.0)) << "raw_sample " << i << " did not arrive";
    if (i == 0) first = s;
    else {
      ASSERT_EQ(s.sequence, prev.sequence + 1) << "sample " << i;
      ASSERT_EQ(s.device_time_us, prev.device_time_us + 10000) << "sample " << i;
    }
    mag_min = std::min(mag_min, s.mag[0]);
    mag_max = std::max(mag_max, s.mag[0]);
    prev = s;
  }
  proto::RawStream off;
  off.enable = false;
  link.command(off);
  const uint64_t t1 = ping(link);

  EXPECT_EQ(link.event_gaps(), 0u);
  EXPECT_EQ(link.decoder().crc_errors, 0u);
  EXPECT_GT(mag_max - mag_min, 1000) << "the simulated board turns: its field changes";
  // Device time went on through 1000 samples at 100 Hz, across the clock's first timer wrap
  // (at 0.67 s, clock.hpp), without stepping back.
  EXPECT_GE(t1, t0 + 9990000u);
  EXPECT_GE(prev.device_time_us, first.device_time_us + 9990000u);
  EXPECT_GT(t1, prev.device_time_us);

  EXPECT_EQ(board.stop(), 0) << board.messages();
  const auto stack = board.stack_high_water();
  ASSERT_TRUE(stack.has_value()) << board.messages();
  EXPECT_LT(stack->first, stack->second);
}

// The strongest check of host verification: the very dataset the Cortex-M4F used, replayed by
// the host's GA, gives the same bits.
TEST(QemuBoard, CalibrateReplayStoreRestart) {
  TempDir dir;
  const std::string nv = (dir.path / "nv.bin").string();
  proto::CalStart start = cal_start_preset("paper", 600);  // reduced generations: CI time
  start.seed = 20240607;
  proto::CalResult result;
  uint32_t boot1 = 0;
  {
    QemuBoard board(paths(), {"--nv", nv, "--seed", "3"});
    BoardLink link(board.pty());
    be_patient(link);
    boot1 = link.hello().boot_id;
    result = calibrate(link, start, 300.0);
    ASSERT_EQ(result.status, proto::ErrorCode::ok)
        << proto::error_code_text(result.status) << " reasons " << result.quality_reasons;
    EXPECT_EQ(result.generations, 600u);
    EXPECT_EQ(result.seed, start.seed);
    EXPECT_EQ(result.dataset_count, 4096);
    EXPECT_GT(result.elapsed_us, 0u);

    const Download d = download(link);
    EXPECT_EQ(d.info.dataset_id, result.dataset_id);
    EXPECT_EQ(d.info.count, 4096);
    EXPECT_EQ(d.crc, result.dataset_crc) << "downloaded bytes differ from the board's dataset";
    EXPECT_EQ(d.info.crc, result.dataset_crc);
    EXPECT_EQ(d.info.settings.generations, start.generations);
    EXPECT_EQ(d.info.settings.seed, start.seed);
    const Replay host = replay(d);
    EXPECT_EQ(compare(result, host), "");

    const auto stored = link.get<proto::CalStore, proto::CalStored>(proto::CalStore{});
    EXPECT_LE(stored.slot, 1);
    const auto state = link.get<proto::CalGet, proto::CalStateReply>(proto::CalGet{});
    EXPECT_EQ(state.state, proto::CalState::stored);
    EXPECT_EQ(board.stop(), 0) << board.messages();
  }
  ASSERT_EQ(fs::file_size(nv), 4096u);

  QemuBoard board(paths(), {"--nv", nv, "--seed", "3"});
  BoardLink link(board.pty());
  be_patient(link);
  const proto::Info info = link.hello();
  EXPECT_NE(info.boot_id, boot1) << "a restarted board has a new boot id";
  EXPECT_EQ(info.cal_state, proto::CalState::stored);
  const auto state = link.get<proto::CalGet, proto::CalStateReply>(proto::CalGet{});
  EXPECT_EQ(state.state, proto::CalState::stored);
  EXPECT_EQ(state.params.source, proto::CalSource::on_device_ga);
  EXPECT_EQ(state.params.dataset_id, result.dataset_id);
  for (int i = 0; i < 9; ++i)
    EXPECT_TRUE(same_bits(state.params.genes[i], result.genes[i])) << "gene " << i;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(state.params.centre[i], result.centre[i]));
  EXPECT_TRUE(same_bits(state.params.scale, result.scale));
  // The stored calibration is applied to the heading output after the restart.
  proto::HeadingStream hs;
  hs.enable = true;
  hs.divider = 10;
  link.command(hs);
  proto::HeadingSample h;
  ASSERT_TRUE(link.wait_event(h, 30.0));
  EXPECT_TRUE(h.calibrated);
  EXPECT_EQ(board.stop(), 0) << board.messages();
}

}  // namespace
