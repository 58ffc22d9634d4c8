// The App on the link: hello/info, ping, the session rule (a repeated request answered from the
// cached reply and never executed twice, across sessions too), and malformed requests.
#include <gtest/gtest.h>

#include <cstring>

#include "host.hpp"
#include "scripts.hpp"

using namespace fw_test;
using proto::ErrorCode;

namespace {

Bench level_bench(bool turntable = false) {
  return Bench([](uint64_t) { return attitude_reading(0, 0, 0); }, turntable);
}

proto::CalStart small_run(uint32_t generations = 50) {
  proto::CalStart s;
  s.dataset_size = 512;
  s.generations = generations;
  s.seed = 42;
  return s;
}

}  // namespace

TEST(FirmwareLink, HelloAnswersInfo) {
  Bench b = level_bench();
  const proto::Info info = b.hello();
  EXPECT_EQ(info.protocol_version, proto::kProtocolVersion);
  EXPECT_EQ(info.firmware_major, ahrs::app::kFirmwareMajor);
  EXPECT_EQ(info.firmware_minor, ahrs::app::kFirmwareMinor);
  EXPECT_EQ(info.boot_id, 0x5eed1234u);
  EXPECT_STREQ(info.serial, "SN-TEST-0001");
  EXPECT_STREQ(info.sensor_model, "fake-scripted");
  EXPECT_FLOAT_EQ(info.mag_scale, 0.1f);
  EXPECT_FLOAT_EQ(info.acc_scale, 1.0f / 4096.0f);
  EXPECT_FLOAT_EQ(info.gyro_scale, 1.0f / 16.0f);
  EXPECT_FLOAT_EQ(info.mag_full_scale, 3276.7f);
  EXPECT_EQ(info.sample_rate_hz, 100);
  EXPECT_EQ(info.max_sample_rate_hz, ahrs::app::kMaxRateHz);
  EXPECT_EQ(info.dataset_capacity, 4096);
  EXPECT_EQ(info.cal_state, proto::CalState::none);
  EXPECT_EQ(info.slots[0].state, proto::SlotState::empty);
  EXPECT_EQ(info.slots[1].state, proto::SlotState::empty);
  EXPECT_EQ(info.capabilities & proto::capability::turntable, 0u);
  EXPECT_NE(info.capabilities & proto::capability::gyro, 0u);
}

TEST(FirmwareLink, BootAnnouncesItselfWithALogEvent) {
  Bench b = level_bench();
  b.poll();
  const auto logs = b.events_of<proto::Log>();
  ASSERT_FALSE(logs.empty());
  EXPECT_EQ(logs[0].code, proto::log_code::boot);
  EXPECT_STREQ(logs[0].text, "ahrs firmware 0.1.0");
  EXPECT_EQ(b.events[0].header.seq, 0u);  // event counter: 0 for the first event after reset
  EXPECT_EQ(b.events[0].header.session, 0u);  // before any hello
}

TEST(FirmwareLink, DerivedBootIdIsNonZero) {
  Bench b = level_bench();
  b.reboot(0);
  EXPECT_NE(b.hello().boot_id, 0u);
}

TEST(FirmwareLink, PingReturnsDeviceTime) {
  Bench b = level_bench();
  b.hello();
  b.clock.t_us = 123456789;
  const auto r = b.request(proto::Ping{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->as<proto::PingReply>().device_time_us, 123456789u);
}

TEST(FirmwareLink, RequestsOutsideTheSessionAreRefused) {
  Bench b = level_bench();
  // No session yet: every request but hello is refused and not executed.
  expect_nack(b.request_as(proto::Ping{}, 77, 1), ErrorCode::bad_session);
  expect_nack(b.request_as(small_run(), 77, 2), ErrorCode::bad_session);
  EXPECT_FALSE(b.app->job().active());
  b.hello(0x1111);
  EXPECT_EQ(expect_nack(b.request_as(proto::Ping{}, 0x2222, 5), ErrorCode::bad_session).detail, 0x1111u);
  expect_nack(b.request_as(proto::Hello{}, 0, 6), ErrorCode::bad_session);  // session 0 never opens
  EXPECT_TRUE(b.request_as(proto::Ping{}, 0x1111, 7)->is<proto::PingReply>());
}

TEST(FirmwareLink, RepeatedRequestIsAnsweredFromTheCacheAndNotExecutedAgain) {
  Bench b = level_bench();
  b.hello(0xABCD);
  const proto::EncodedFrame start = b.encode(small_run(), 0xABCD, 10);
  b.send_bytes(start.bytes, start.size);
  const auto first = b.await_reply(10);
  ASSERT_TRUE(first);
  const uint32_t id = expect_ack(first).value;
  EXPECT_TRUE(b.app->job().collecting());
  b.run_for(200000);  // 20 samples collected by the first run
  const uint32_t collected = b.app->job().dataset().count;
  EXPECT_GE(collected, 19u);
  const uint32_t executed = b.app->counters().requests;

  // The host lost the reply and sends the very same frame again.
  b.send_bytes(start.bytes, start.size);
  const auto again = b.await_reply(10);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->payload, first->payload);  // byte for byte the cached reply
  EXPECT_EQ(b.app->counters().requests, executed);
  EXPECT_EQ(b.app->counters().replays, 1u);
  EXPECT_EQ(b.app->job().dataset_id(), id);  // no second run was started...
  EXPECT_GE(b.app->job().dataset().count, collected);  // ...and the first one goes on

  // A new request (new seq) with the same content is executed: the board is busy.
  expect_nack(b.request_as(small_run(), 0xABCD, 11), ErrorCode::busy);
}

TEST(FirmwareLink, SameSeqWithOtherContentIsRefused) {
  Bench b = level_bench();
  b.hello(0xABCD);
  proto::SetSampleRate r50;
  r50.rate_hz = 50;
  EXPECT_EQ(expect_ack(b.request_as(r50, 0xABCD, 3)).value, 50u);
  proto::SetSampleRate r20;
  r20.rate_hz = 20;
  expect_nack(b.request_as(r20, 0xABCD, 3), ErrorCode::sequence_reused);
  EXPECT_EQ(b.app->sampler().rate_hz(), 50u);
}

TEST(FirmwareLink, NewSessionNeverReceivesAStaleCachedReply) {
  Bench b = level_bench();
  b.hello(0x1000);
  b.clock.t_us = 5000;
  const auto old_reply = b.request_as(proto::Ping{}, 0x1000, 9);
  ASSERT_TRUE(old_reply);
  // Another host (or the same after a restart) opens a new session and happens to reuse seq 9.
  b.session = 0x2000;
  b.seq = 0;
  b.hello(0x2000);
  b.clock.t_us = 777000;
  const auto fresh = b.request_as(proto::Ping{}, 0x2000, 9);
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->as<proto::PingReply>().device_time_us, 777000u);  // executed, not replayed
  EXPECT_EQ(b.app->counters().replays, 0u);
  // The old session is closed: its retry is refused rather than answered from any cache.
  expect_nack(b.request_as(proto::Ping{}, 0x1000, 9), ErrorCode::bad_session);
  // Re-opening with the previous id is a new session as well.
  b.hello(0x1000);
  b.clock.t_us = 999000;
  EXPECT_EQ(b.request_as(proto::Ping{}, 0x1000, 9)->as<proto::PingReply>().device_time_us, 999000u);
}

TEST(FirmwareLink, RepeatedHelloIsReplayedNotReopened) {
  Bench b = level_bench();
  const proto::EncodedFrame hello = b.encode(proto::Hello{}, 0x4242, 1);
  b.send_bytes(hello.bytes, hello.size);
  const auto first = b.await_reply(1);
  b.send_bytes(hello.bytes, hello.size);
  const auto second = b.await_reply(1);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->payload, second->payload);
  EXPECT_EQ(b.app->counters().replays, 1u);
}

TEST(FirmwareLink, HelloWithoutACommonVersionIsRefused) {
  Bench b = level_bench();
  proto::Hello h;
  h.min_version = 2;
  h.max_version = 3;
  const proto::Nack n = expect_nack(b.request_as(h, 0x99, 1), ErrorCode::unsupported_version);
  EXPECT_EQ(n.detail, 1u | (1u << 8));
  expect_nack(b.request_as(proto::Ping{}, 0x99, 2), ErrorCode::bad_session);  // no session opened
  h.min_version = 3;
  h.max_version = 2;
  expect_nack(b.request_as(h, 0x99, 3), ErrorCode::bad_value);
}

TEST(FirmwareLink, FrameOfAnotherProtocolVersionGetsUnsupportedVersion) {
  Bench b = level_bench();
  b.hello(0x77);
  uint8_t raw[proto::kMaxRawFrame];
  proto::FrameHeader h;
  h.version = 9;
  h.type = proto::Ping::kType;
  h.session = 0x77;
  h.seq = 5;
  proto::write_header(h, raw);
  size_t n = 0;
  uint8_t out[proto::kMaxEncodedFrame];
  ASSERT_EQ(proto::finish_frame(raw, 0, out, sizeof out, n), proto::Status::ok);
  b.send_bytes(out, n);
  const proto::Nack nack = expect_nack(b.await_reply(5), ErrorCode::unsupported_version);
  EXPECT_EQ(nack.detail, 1u | (1u << 8));
}

TEST(FirmwareLink, UnknownTypeAndBadLengthAreNacked) {
  Bench b = level_bench();
  b.hello(0x55);
  uint8_t raw[proto::kMaxRawFrame];
  proto::FrameHeader h;
  h.type = proto::MsgType{0x50};
  h.session = 0x55;
  h.seq = 20;
  proto::write_header(h, raw);
  uint8_t out[proto::kMaxEncodedFrame];
  size_t n = 0;
  ASSERT_EQ(proto::finish_frame(raw, 0, out, sizeof out, n), proto::Status::ok);
  b.send_bytes(out, n);
  expect_nack(b.await_reply(20), ErrorCode::unknown_message);

  // set_sample_rate with one byte too many.
  h.type = proto::SetSampleRate::kType;
  h.seq = 21;
  proto::write_header(h, raw);
  raw[proto::kHeaderSize] = 50;
  raw[proto::kHeaderSize + 1] = 0;
  raw[proto::kHeaderSize + 2] = 7;
  ASSERT_EQ(proto::finish_frame(raw, 3, out, sizeof out, n), proto::Status::ok);
  b.send_bytes(out, n);
  EXPECT_EQ(expect_nack(b.await_reply(21), ErrorCode::bad_length).detail, 3u);
  EXPECT_EQ(b.app->sampler().rate_hz(), 100u);

  // A reply sent to the board is not a request: ignored, no answer.
  proto::EncodedFrame f;
  ASSERT_EQ(proto::encode_message(proto::PingReply{}, proto::Kind::reply, 0x55, 22, f), proto::Status::ok);
  b.send_bytes(f.bytes, f.size);
  EXPECT_FALSE(b.await_reply(22, 0, 5));
}

TEST(FirmwareLink, GarbageBetweenFramesIsSurvived) {
  Bench b = level_bench();
  b.hello(0x66);
  // Line noise ending in a delimiter: the decoder drops it and the next frame is fine.
  const uint8_t junk[] = {0x13, 0x37, 0x00, 0xff, 0xfe, 0x00, 0x05, 0x00};
  b.send_bytes(junk, sizeof junk);
  b.clock.t_us = 4242;
  auto r = b.request(proto::Ping{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->as<proto::PingReply>().device_time_us, 4242u);
  EXPECT_GT(b.app->link_counters().garbage_bytes + b.app->link_counters().short_frames, 0u);
  // Noise right before a frame (no delimiter between) spoils that frame only: no reply, and
  // the host's retry of the same bytes is answered.
  const uint8_t glued[] = {0x02, 0x41};
  b.send_bytes(glued, sizeof glued);
  const proto::EncodedFrame ping = b.encode(proto::Ping{}, 0x66, 50);
  b.send_bytes(ping.bytes, ping.size);
  EXPECT_FALSE(b.await_reply(50, 0, 3));
  const uint32_t crc_errors = b.app->link_counters().crc_errors + b.app->link_counters().short_frames;
  EXPECT_GT(crc_errors, 0u);
  b.send_bytes(ping.bytes, ping.size);
  r = b.await_reply(50);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->is<proto::PingReply>());
  // The board said so, once (rate limited to one warning a second).
  b.run_for(1100000, 10000);
  int link_logs = 0;
  for (const auto& l : b.events_of<proto::Log>()) link_logs += l.code == proto::log_code::link_error;
  EXPECT_EQ(link_logs, 1);
}

TEST(FirmwareLink, TurntableOnlyWhenTheBoardHasOne) {
  Bench plain = level_bench(false);
  plain.hello();
  proto::Turntable t;
  t.heading_deg = 125;
  t.pitch_deg = 5;
  t.roll_deg = -3;
  expect_nack(plain.request(t), ErrorCode::unknown_message);

  Bench emu = level_bench(true);
  EXPECT_NE(emu.hello().capabilities & proto::capability::turntable, 0u);
  expect_ack(emu.request(t));
  EXPECT_EQ(emu.turntable.holds, 1);
  EXPECT_FLOAT_EQ(emu.turntable.heading, 125.0f);
  EXPECT_FLOAT_EQ(emu.turntable.pitch, 5.0f);
  EXPECT_FLOAT_EQ(emu.turntable.roll, -3.0f);
  t.heading_deg = 360.0f;
  expect_nack(emu.request(t), ErrorCode::bad_value);
  EXPECT_EQ(emu.turntable.holds, 1);
  proto::Turntable resume;
  resume.mode = proto::TurntableMode::resume_manoeuvre;
  expect_ack(emu.request(resume));
  EXPECT_EQ(emu.turntable.resumes, 1);
}
