// The board against what PROTOCOL.md (and the emulator's README) say it does. Each test quotes
// the document's sentence and checks the App's behaviour behind it, so neither can change alone:
// the document tests of tests/protocol hold the library to the layouts and examples, these hold
// the board to the prose.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "ahrs/app/cal_job.hpp"
#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using proto::ErrorCode;

namespace {

// The file with every run of blanks (line breaks included) made one space, so a sentence can be
// found whatever its line wrapping.
std::string document(const std::string& relative) {
  std::ifstream in(std::string(AHRS_SOURCE_DIR) + "/" + relative);
  EXPECT_TRUE(in.good()) << "cannot read " << relative;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string out;
  bool blank = false;
  for (char c : ss.str()) {
    const bool b = c == ' ' || c == '\n' || c == '\t';
    if (b && blank) continue;
    out += b ? ' ' : c;
    blank = b;
  }
  return out;
}

void expect_says(const std::string& relative, const std::string& sentence) {
  EXPECT_NE(document(relative).find(sentence), std::string::npos)
      << relative << " no longer says: " << sentence;
}

const std::string kProtocol = "protocol/PROTOCOL.md";

Bench level_bench(bool turntable = false) {
  return Bench([](uint64_t) { return attitude_reading(0, 0, 0); }, turntable);
}

// A frame of any type with an empty payload, as a request of the bench's session.
void send_type(Bench& b, uint8_t type, uint32_t seq) {
  uint8_t raw[proto::kMaxRawFrame];
  proto::FrameHeader h;
  h.type = proto::MsgType{type};
  h.session = b.session;
  h.seq = seq;
  proto::write_header(h, raw);
  uint8_t out[proto::kMaxEncodedFrame];
  size_t n = 0;
  ASSERT_EQ(proto::finish_frame(raw, 0, out, sizeof out, n), proto::Status::ok);
  b.send_bytes(out, n);
}

std::optional<proto::CalResult> poll_until_result(Bench& b, uint64_t collect_step_us,
                                                  uint64_t fit_step_us, int max_polls = 400000) {
  for (int i = 0; i < max_polls; ++i) {
    b.clock.t_us += b.app->job().collecting() ? collect_step_us : fit_step_us;
    b.poll();
    const auto r = b.events_of<proto::CalResult>();
    if (!r.empty()) return r.back();
  }
  return std::nullopt;
}

}  // namespace

TEST(BoardDocument, EveryUnknownTypeIsAnsweredWithUnknownMessage) {
  expect_says(kProtocol, "An unknown type is answered with `nack unknown_message`");
  expect_says(kProtocol, "0x00 and 0xff are never used");
  Bench b = level_bench();
  b.hello(0x77);
  uint32_t seq = 100;
  // The two values no message uses, a reserved, an emulator-only number the board does not
  // implement, and a vendor one.
  for (const uint8_t type : {0x00, 0xff, 0x50, 0x7f, 0x80, 0xf0}) {
    SCOPED_TRACE(type);
    send_type(b, type, ++seq);
    const proto::Nack n = expect_nack(b.await_reply(seq), ErrorCode::unknown_message);
    EXPECT_EQ(static_cast<uint8_t>(n.request_type), type);
  }
}

TEST(BoardDocument, CalStateWithStateNoneIsAllZero) {
  expect_says(kProtocol, "The active calibration (all zero with state none) and both slots.");
  Bench b = level_bench();
  b.hello();
  const auto r = b.request(proto::CalGet{});
  ASSERT_TRUE(r && r->is<proto::CalStateReply>());
  EXPECT_EQ(r->as<proto::CalStateReply>().state, proto::CalState::none);
  // params: from offset 2 (after state and active_slot) to the slots at 66.
  ASSERT_GE(r->payload.size(), 66u);
  for (size_t i = 2; i < 66; ++i) EXPECT_EQ(r->payload[i], 0) << "params byte " << i;
}

TEST(BoardDocument, ProgressAtLeastEvery250msWhenALoopTurnTakes40ms) {
  expect_says(kProtocol, "the board sends `cal_progress` at least every 250 ms of device time");
  // Main-loop turns of 40 ms of device time (within the board's bound on a turn) and a run
  // long enough that the 1 % rule alone would leave gaps of seconds.
  static_assert(40000 <= ahrs::app::kMaxTurnUs);
  Bench b([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
  b.hello();
  proto::CalStart s;
  s.dataset_size = 512;
  s.generations = 7500;
  s.seed = 3;
  expect_ack(b.request(s));
  const auto result = poll_until_result(b, 40000, 40000);
  ASSERT_TRUE(result);
  const auto frames = b.frames_of<proto::CalProgress>();
  ASSERT_GT(frames.size(), 20u);
  uint64_t worst = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    const uint64_t dt = frames[i]->as<proto::CalProgress>().elapsed_us -
                        frames[i - 1]->as<proto::CalProgress>().elapsed_us;
    worst = std::max(worst, dt);
  }
  EXPECT_LE(worst, 250000u) << "the longest gap between two cal_progress";
}

TEST(BoardDocument, TheBoardSendsOneDelimiterAfterReset) {
  expect_says(kProtocol, "The board sends one 0x00 after reset");
  Bench b = level_bench();
  b.poll();
  ASSERT_FALSE(b.raw_tx.empty());
  EXPECT_EQ(b.raw_tx[0], 0x00);
  // Its boot log follows, whole.
  ASSERT_FALSE(b.events_of<proto::Log>().empty());
  EXPECT_EQ(b.events_of<proto::Log>()[0].code, proto::log_code::boot);
  b.reboot();
  b.raw_tx.clear();
  b.poll();
  ASSERT_FALSE(b.raw_tx.empty());
  EXPECT_EQ(b.raw_tx[0], 0x00);
}

TEST(BoardDocument, HelloWithMinAboveMaxIsBadValueAndOpensNoSession) {
  expect_says(kProtocol,
              "`nack bad_value` (offset 1) when min_version > max_version; a refused hello opens "
              "no session");
  Bench b = level_bench();
  b.session = 0x4242;
  proto::Hello h;
  h.min_version = 2;
  h.max_version = 1;
  const proto::Nack n = expect_nack(b.request(h), ErrorCode::bad_value);
  EXPECT_EQ(n.offset, 1u);
  expect_nack(b.request(proto::Ping{}), ErrorCode::bad_session);
}

TEST(BoardDocument, BestFitnessIsTheSubsetsWhileFittingAndTheDatasetsWhenDone) {
  expect_says(kProtocol,
              "while fitting, F of the best individual on the generation's subset; with phase "
              "done, F over the whole dataset (`cal_result.sse`)");
  Bench b([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
  b.hello();
  proto::CalStart s;
  s.dataset_size = 4096;  // the scripted manoeuvre's full sphere
  s.generations = 200;
  s.seed = 5;
  expect_ack(b.request(s));
  const auto result = poll_until_result(b, 10000, 3000);
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, ErrorCode::ok);
  const auto progress = b.events_of<proto::CalProgress>();
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back().phase, proto::CalPhase::done);
  EXPECT_EQ(progress.back().best_fitness, result->sse);
  // While fitting it is the subset's: once converged, the sum over 64 samples is a fraction of
  // the sum over all 4096.
  const proto::CalProgress* last_fitting = nullptr;
  for (const auto& p : progress)
    if (p.phase == proto::CalPhase::fitting && p.generation > 0) last_fitting = &p;
  ASSERT_NE(last_fitting, nullptr);
  EXPECT_LT(last_fitting->best_fitness, result->sse / 4);
  // And the coverage shown once the dataset is complete is the gates' figure on the result: the
  // full sphere, every gene determined.
  const proto::CalProgress* first_fitting = nullptr;
  for (const auto& p : progress)
    if (first_fitting == nullptr && p.phase == proto::CalPhase::fitting) first_fitting = &p;
  ASSERT_NE(first_fitting, nullptr);
  EXPECT_EQ(first_fitting->coverage, result->coverage);
  EXPECT_EQ(result->coverage, 1.0f);
}

TEST(BoardDocument, DipIsReportedWhenTheDatasetHasAccelerometerData) {
  expect_says(kProtocol,
              "mean dip of the corrected field, whether or not the fit used the accelerometer "
              "term; 0 when the dataset has no accelerometer data (`acc_scale` 0)");
  Bench b([](uint64_t t) { return manoeuvre_reading(t, Distortion{}); });
  b.hello();
  proto::CalStart s;
  s.dataset_size = 4096;
  s.generations = 300;
  s.seed = 11;
  s.use_accelerometer = false;
  expect_ack(b.request(s));
  const auto result = poll_until_result(b, 10000, 3000);
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, ErrorCode::ok) << proto::error_code_text(result->status);
  // The script's gravity is at 70° from the true field: a dip of 70°, within what the fit
  // leaves of the distortion.
  EXPECT_NEAR(result->dip_deg, 70.0, 1.0);
}

TEST(BoardDocument, TurntablePitchOutsidePlusMinus90IsRefused) {
  expect_says("firmware/ports/emu/README.md",
              "a pitch outside ±90° or a roll outside ±180° is refused with `nack bad_value`");
  Bench b = level_bench(true);
  b.hello();
  proto::Turntable t;
  t.heading_deg = 10;
  t.pitch_deg = 91;
  EXPECT_EQ(expect_nack(b.request(t), ErrorCode::bad_value).offset, 5u);
  t.pitch_deg = 90;
  expect_ack(b.request(t));
  EXPECT_FLOAT_EQ(b.turntable.pitch, 90.0f);
  t.roll_deg = -180.5f;
  EXPECT_EQ(expect_nack(b.request(t), ErrorCode::bad_value).offset, 9u);
}

TEST(BoardDocument, ABoardHeldStillNeverStopsOnCoverageAndShowsTheGatesFigure) {
  expect_says(kProtocol,
              "or when `coverage_target` > 0 is reached by that figure while the coverage and "
              "field_radius gates would pass");
  // Held still at heading 90°, with a few counts of sensor noise: the noise alone fills every
  // direction cell around its own tiny sphere, yet it determines no gene.
  Bench b([](uint64_t t) {
    ahrs::app::SensorReading r = attitude_reading(90, 0, 0);
    uint32_t h = static_cast<uint32_t>(t / 10000) * 2654435761u;
    for (int a = 0; a < 3; ++a) {
      h ^= h >> 13;
      h *= 0x5bd1e995u;
      r.mag[a] = static_cast<int16_t>(r.mag[a] + static_cast<int>(h % 7) - 3);
    }
    return r;
  });
  b.hello();
  proto::CalStart s;
  s.dataset_size = 1024;
  s.generations = 100;
  s.seed = 9;
  s.coverage_target = 0.8f;
  expect_ack(b.request(s));
  const auto result = poll_until_result(b, 10000, 3000);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->dataset_count, 1024) << "collection stopped on coverage";
  EXPECT_NE(result->status, ErrorCode::ok);
  std::vector<proto::CalProgress> collecting, fitting;
  for (const auto& p : b.events_of<proto::CalProgress>())
    (p.phase == proto::CalPhase::collecting ? collecting : fitting).push_back(p);
  ASSERT_FALSE(collecting.empty());
  ASSERT_FALSE(fitting.empty());
  for (const auto& p : collecting)
    EXPECT_LT(p.coverage, s.coverage_target) << "at " << p.samples_collected << " samples";
  // The figure shown once the dataset is complete is the one the gate reports with the result.
  EXPECT_EQ(fitting.front().coverage, result->coverage);
  std::printf("held still: status %s, coverage %.4f\n", proto::error_code_text(result->status),
              result->coverage);
}
