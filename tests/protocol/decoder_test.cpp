// The push decoder against what a serial line does to frames: garbage, truncation, wrong CRCs,
// oversize frames, frames split anywhere, frames back to back, lost and corrupted delimiters.
#include <gtest/gtest.h>

#include <vector>

#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::bytes_of;
using test::feed_all;
using test::raw_of;
using test::Rng;
using test::stuff;

constexpr uint32_t kSession = 0x1a2b3c4d;

std::vector<uint8_t> sample_frame(uint32_t seq, int16_t base = 100) {
  RawSample m;
  m.device_time_us = 1000u * seq;
  m.sequence = seq;
  for (int i = 0; i < 3; ++i) {
    m.mag[i] = static_cast<int16_t>(base + i);
    m.acc[i] = static_cast<int16_t>(-base - i);
  }
  m.mag_scale = 0.015625f;
  EncodedFrame f;
  EXPECT_EQ(encode_event(m, kSession, seq, f), Status::ok);
  return bytes_of(f);
}

std::vector<uint8_t> cat(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(FrameDecoder, DeliversOneFrameAtItsDelimiter) {
  const std::vector<uint8_t> f = sample_frame(5);
  FrameDecoder d;
  for (size_t i = 0; i + 1 < f.size(); ++i) ASSERT_EQ(d.feed(f[i]), FeedResult::none) << i;
  ASSERT_EQ(d.feed(f.back()), FeedResult::frame);
  const Frame& fr = d.frame();
  EXPECT_EQ(fr.header.version, kProtocolVersion);
  EXPECT_EQ(fr.header.type, msg_type::raw_sample);
  EXPECT_EQ(fr.header.kind, Kind::event);
  EXPECT_EQ(fr.header.session, kSession);
  EXPECT_EQ(fr.header.seq, 5u);
  RawSample m;
  ASSERT_EQ(decode_message(fr, m), Status::ok);
  EXPECT_EQ(m.sequence, 5u);
  EXPECT_EQ(m.mag[2], 102);
  EXPECT_EQ(m.acc[1], -101);
  EXPECT_EQ(d.counters().frames_ok, 1u);
  EXPECT_EQ(d.counters().garbage_bytes, 0u);
  EXPECT_EQ(d.state(), FrameDecoder::State::code);
}

TEST(FrameDecoder, GarbageBeforeAFrameIsDroppedAtTheNextDelimiter) {
  Rng r(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> junk(1 + r.below(600));
    for (auto& b : junk) b = static_cast<uint8_t>(r.next());
    junk.push_back(0x00);  // the host's leading delimiter ends whatever came before
    FrameDecoder d;
    const auto log = feed_all(d, cat(junk, sample_frame(9)));
    ASSERT_FALSE(log.frames.empty()) << trial;
    EXPECT_EQ(log.frames.back().header.seq, 9u);
    // Random junk is never a valid frame (CRC-32C); it may count as several rejects.
    for (const Frame& f : log.frames) EXPECT_EQ(f.header.seq, 9u) << trial;
    EXPECT_EQ(log.frames.size(), 1u);
    const DecoderCounters& c = d.counters();
    EXPECT_EQ(c.frames_ok, 1u);
    EXPECT_EQ(c.crc_errors + c.short_frames + c.oversize + c.bad_version + c.bad_header,
              log.errors.size());
    EXPECT_GT(c.garbage_bytes, 0u);
  }
}

TEST(FrameDecoder, GarbageWithoutDelimiterCostsOnlyTheNextFrame) {
  const std::vector<uint8_t> junk = {0x13, 0x37, 0x42};
  FrameDecoder d;
  const auto log = feed_all(d, cat(cat(junk, sample_frame(1)), sample_frame(2)));
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.frames[0].header.seq, 2u);
  EXPECT_EQ(d.counters().frames_ok, 1u);
  EXPECT_EQ(log.errors.size(), 1u);
}

TEST(FrameDecoder, TruncatedAtEveryLengthIsRejectedAndTheNextFrameAccepted) {
  const std::vector<uint8_t> f = sample_frame(3);
  for (size_t keep = 0; keep + 1 < f.size(); ++keep) {
    std::vector<uint8_t> cut(f.begin(), f.begin() + static_cast<long>(keep));
    cut.push_back(0x00);  // the delimiter arrives early: the rest was lost
    FrameDecoder d;
    const auto log = feed_all(d, cat(cut, sample_frame(4)));
    ASSERT_EQ(log.frames.size(), 1u) << keep;
    EXPECT_EQ(log.frames[0].header.seq, 4u) << keep;
    if (keep == 0) {
      EXPECT_EQ(d.counters().empty_frames, 1u);
      EXPECT_TRUE(log.errors.empty());
    } else {
      ASSERT_EQ(log.errors.size(), 1u) << keep;
      EXPECT_TRUE(log.errors[0] == Status::short_frame || log.errors[0] == Status::crc_mismatch)
          << keep << " " << status_text(log.errors[0]);
    }
  }
}

TEST(FrameDecoder, TooShortFramesAreCounted) {
  FrameDecoder d;
  // 15 raw bytes stuffed correctly: one byte short of a header and a CRC.
  const std::vector<uint8_t> raw(15, 0x01);
  const auto log = feed_all(d, stuff(raw));
  EXPECT_TRUE(log.frames.empty());
  ASSERT_EQ(log.errors.size(), 1u);
  EXPECT_EQ(log.errors[0], Status::short_frame);
  EXPECT_EQ(d.counters().short_frames, 1u);
  EXPECT_EQ(d.counters().garbage_bytes, 16u);
}

TEST(FrameDecoder, WrongCrcIsRejectedForEveryBitOfTheFrame) {
  EncodedFrame ef;
  Ping p;
  ASSERT_EQ(encode_request(p, kSession, 1, ef), Status::ok);
  const std::vector<uint8_t> raw = raw_of(ef);
  ASSERT_EQ(raw.size(), kMinRawFrame);
  for (size_t bit = 0; bit < raw.size() * 8; ++bit) {
    std::vector<uint8_t> bad = raw;
    bad[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    FrameDecoder d;
    const auto log = feed_all(d, stuff(bad));
    EXPECT_TRUE(log.frames.empty()) << bit;
    ASSERT_EQ(log.errors.size(), 1u) << bit;
    EXPECT_EQ(log.errors[0], Status::crc_mismatch) << bit;
    EXPECT_EQ(d.counters().crc_errors, 1u);
  }
}

TEST(FrameDecoder, OversizeFrameIsDiscardedUpToItsDelimiter) {
  // A well-formed frame with a 257-byte payload: one byte over the limit.
  std::vector<uint8_t> raw(kHeaderSize + kMaxPayload + 1, 0x5a);
  FrameHeader h;
  h.type = msg_type::ping;
  write_header(h, raw.data());
  const uint32_t crc = crc32c(raw.data(), raw.size());
  for (int i = 0; i < 4; ++i) raw.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  FrameDecoder d;
  const auto log = feed_all(d, cat(stuff(raw), sample_frame(8)));
  ASSERT_EQ(log.errors.size(), 1u);
  EXPECT_EQ(log.errors[0], Status::oversize);
  EXPECT_EQ(d.counters().oversize, 1u);
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.frames[0].header.seq, 8u);
  EXPECT_EQ(d.counters().garbage_bytes, stuff(raw).size() - 1);
}

TEST(FrameDecoder, LongestFrameIsAccepted) {
  // 256 payload bytes, none zero: the stuffed frame has two 0xff blocks, 275 bytes with delimiter.
  std::vector<uint8_t> payload(kMaxPayload, 0xa5);
  FrameHeader h;
  h.type = msg_type::log;
  h.kind = Kind::event;
  h.session = 0x01010101;
  h.seq = 0x01010101;
  EncodedFrame ef;
  ASSERT_EQ(encode_frame(h, payload.data(), payload.size(), ef), Status::ok);
  FrameDecoder d;
  const auto log = feed_all(d, bytes_of(ef));
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.payloads[0], payload);
  EXPECT_EQ(ef.size, kMaxEncodedFrame);
}

TEST(FrameDecoder, EndlessGarbageWithoutZeroIsOneOversize) {
  FrameDecoder d;
  std::vector<uint8_t> junk(5000, 0x77);
  const auto log = feed_all(d, junk);
  ASSERT_EQ(log.errors.size(), 1u);
  EXPECT_EQ(d.state(), FrameDecoder::State::discard);
  EXPECT_EQ(d.counters().garbage_bytes, 5000u);
  const auto log2 = feed_all(d, cat({0x00}, sample_frame(1)));
  EXPECT_EQ(log2.frames.size(), 1u);
}

TEST(FrameDecoder, FrameSplitAtEveryPosition) {
  const std::vector<uint8_t> f = sample_frame(11);
  for (size_t split = 0; split <= f.size(); ++split) {
    FrameDecoder d;
    const auto a = feed_all(d, std::vector<uint8_t>(f.begin(), f.begin() + static_cast<long>(split)));
    if (split < f.size()) {
      EXPECT_TRUE(a.frames.empty()) << split;
    }
    const auto b = feed_all(d, std::vector<uint8_t>(f.begin() + static_cast<long>(split), f.end()));
    ASSERT_EQ(a.frames.size() + b.frames.size(), 1u) << split;
    EXPECT_TRUE(a.errors.empty() && b.errors.empty()) << split;
    const Frame& got = a.frames.empty() ? b.frames[0] : a.frames[0];
    EXPECT_EQ(got.header.seq, 11u);
  }
}

TEST(FrameDecoder, TwoFramesBackToBack) {
  FrameDecoder d;
  auto log = feed_all(d, cat(sample_frame(1), sample_frame(2)));
  ASSERT_EQ(log.frames.size(), 2u);
  EXPECT_EQ(log.frames[0].header.seq, 1u);
  EXPECT_EQ(log.frames[1].header.seq, 2u);
  // Extra delimiters between and before frames are harmless.
  log = feed_all(d, cat(cat({0x00, 0x00}, sample_frame(3)), cat({0x00}, sample_frame(4))));
  ASSERT_EQ(log.frames.size(), 2u);
  EXPECT_TRUE(log.errors.empty());
  EXPECT_EQ(d.counters().empty_frames, 3u);
}

TEST(FrameDecoder, CorruptedDelimiterLosesOnlyTheTwoFramesItJoins) {
  for (uint8_t replacement : {uint8_t{0x01}, uint8_t{0x55}, uint8_t{0xff}}) {
    std::vector<uint8_t> a = sample_frame(1), b = sample_frame(2), c = sample_frame(3);
    a.back() = replacement;  // a's delimiter is corrupted: a and b arrive as one frame
    FrameDecoder d;
    const auto log = feed_all(d, cat(cat(a, b), c));
    ASSERT_EQ(log.frames.size(), 1u) << int(replacement);
    EXPECT_EQ(log.frames[0].header.seq, 3u);
    EXPECT_EQ(log.errors.size(), 1u);
  }
  // A lost delimiter (dropped byte) does the same.
  std::vector<uint8_t> a = sample_frame(1);
  a.pop_back();
  FrameDecoder d;
  const auto log = feed_all(d, cat(cat(a, sample_frame(2)), sample_frame(3)));
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.frames[0].header.seq, 3u);
}

TEST(FrameDecoder, LostByteInsideAFrame) {
  const std::vector<uint8_t> f = sample_frame(21);
  for (size_t lost = 0; lost + 1 < f.size(); ++lost) {
    std::vector<uint8_t> g = f;
    g.erase(g.begin() + static_cast<long>(lost));
    FrameDecoder d;
    const auto log = feed_all(d, cat(g, sample_frame(22)));
    ASSERT_EQ(log.frames.size(), 1u) << lost;
    EXPECT_EQ(log.frames[0].header.seq, 22u) << lost;
  }
}

TEST(FrameDecoder, OtherVersionIsReportedWithItsHeader) {
  std::vector<uint8_t> raw(kMinRawFrame, 0);
  FrameHeader h;
  h.version = 2;
  h.type = msg_type::ping;
  h.session = kSession;
  h.seq = 77;
  write_header(h, raw.data());
  const uint32_t crc = crc32c(raw.data(), kHeaderSize);
  for (int i = 0; i < 4; ++i) raw[kHeaderSize + i] = static_cast<uint8_t>(crc >> (8 * i));
  FrameDecoder d;
  const auto log = feed_all(d, stuff(raw));
  EXPECT_TRUE(log.frames.empty());
  ASSERT_EQ(log.errors.size(), 1u);
  EXPECT_EQ(log.errors[0], Status::bad_version);
  EXPECT_EQ(d.counters().bad_version, 1u);
  EXPECT_EQ(d.frame().header.version, 2);
  EXPECT_EQ(d.frame().header.seq, 77u);
  EXPECT_EQ(d.frame().header.session, kSession);
}

TEST(FrameDecoder, UndefinedKindOrFlagsAreBadHeaders) {
  for (int variant = 0; variant < 2; ++variant) {
    std::vector<uint8_t> raw(kMinRawFrame, 0);
    FrameHeader h;
    h.type = msg_type::ping;
    write_header(h, raw.data());
    if (variant == 0) raw[2] = 3;     // kind 3 is undefined
    else raw[3] = 0x80;               // a reserved flag
    const uint32_t crc = crc32c(raw.data(), kHeaderSize);
    for (int i = 0; i < 4; ++i) raw[kHeaderSize + i] = static_cast<uint8_t>(crc >> (8 * i));
    FrameDecoder d;
    const auto log = feed_all(d, stuff(raw));
    EXPECT_TRUE(log.frames.empty());
    ASSERT_EQ(log.errors.size(), 1u);
    EXPECT_EQ(log.errors[0], Status::bad_header);
    EXPECT_EQ(d.counters().bad_header, 1u);
  }
  // ...and the encoder refuses to produce them.
  FrameHeader h;
  h.flags = 1;
  EncodedFrame ef;
  EXPECT_EQ(encode_frame(h, nullptr, 0, ef), Status::bad_header);
  h.flags = 0;
  h.kind = static_cast<Kind>(3);
  EXPECT_EQ(encode_frame(h, nullptr, 0, ef), Status::bad_header);
}

TEST(FrameDecoder, ResetDropsAPartialFrame) {
  const std::vector<uint8_t> f = sample_frame(1);
  FrameDecoder d;
  feed_all(d, std::vector<uint8_t>(f.begin(), f.begin() + 10));
  EXPECT_GT(d.pending(), 0u);
  d.reset();
  EXPECT_EQ(d.pending(), 0u);
  const auto log = feed_all(d, sample_frame(2));
  ASSERT_EQ(log.frames.size(), 1u);
  EXPECT_EQ(log.frames[0].header.seq, 2u);
  d.reset_counters();
  EXPECT_EQ(d.counters().frames_ok, 0u);
}

TEST(FrameEncoder, RefusesLargePayloadsAndSmallBuffers) {
  std::vector<uint8_t> payload(kMaxPayload + 1, 1);
  FrameHeader h;
  h.type = msg_type::ping;
  EncodedFrame ef;
  EXPECT_EQ(encode_frame(h, payload.data(), payload.size(), ef), Status::payload_too_large);
  EXPECT_EQ(ef.size, 0u);
  uint8_t small[17];
  size_t n = 1;
  EXPECT_EQ(encode_frame(h, nullptr, 0, small, sizeof small, n), Status::buffer_too_small);
  EXPECT_EQ(n, 0u);
  uint8_t exact[18];
  EXPECT_EQ(encode_frame(h, nullptr, 0, exact, sizeof exact, n), Status::ok);
  EXPECT_EQ(n, 18u);
  EXPECT_EQ(exact[17], 0x00);
}

}  // namespace
}  // namespace ahrs::protocol
