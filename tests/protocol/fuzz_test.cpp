// 10^6 frames through a noisy line: each byte is bit-flipped with probability 1/1000 and,
// independently, dropped with probability 1/1000. Checks that no corrupted frame is ever
// accepted and that every frame the line left intact is delivered: exactly the intact frames
// come out, byte for byte. Fixed seed, own PRNG: the same run on every machine.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <vector>

#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::random_message;
using test::Rng;

constexpr uint32_t kFrames = 1000000;
constexpr uint32_t kSession = 0x600dcafe;

// The frame with sequence number i: its type and content are a function of i alone. Mostly
// stream-sized frames, with a long dataset chunk (long COBS blocks) every 16th.
void frame_for(uint32_t i, EncodedFrame& out) {
  Rng r(0x5eed0000ULL + i);
  Status s = Status::ok;
  switch (i % 16) {
    case 0: s = encode_reply(random_message<DatasetChunk>(r), FrameHeader{1, msg_type::dataset_read, Kind::request, 0, kSession, i}, out); break;
    case 1: case 5: case 9: s = encode_event(random_message<HeadingSample>(r), kSession, i, out); break;
    case 2: s = encode_event(random_message<CalProgress>(r), kSession, i, out); break;
    case 3: s = encode_request(Ping{}, kSession, i, out); break;
    case 7: s = encode_reply(random_message<Nack>(r), FrameHeader{1, msg_type::ping, Kind::request, 0, kSession, i}, out); break;
    default: s = encode_event(random_message<RawSample>(r), kSession, i, out); break;
  }
  ASSERT_EQ(s, Status::ok);
}

TEST(Fuzz, MillionFramesWithFlipsAndDropsNeverAcceptACorruptedFrame) {
  Rng line(0xf1195);
  FrameDecoder d;
  uint64_t bytes = 0, flips = 0, drops = 0, delivered = 0, corrupted_accepted = 0;
  uint64_t intact = 0, intact_delivered = 0;
  bool prev_delimiter_ok = true;  // the 0x00 ending the previous frame arrived unharmed
  EncodedFrame ef;
  std::vector<uint8_t> got;
  for (uint32_t i = 0; i < kFrames; ++i) {
    frame_for(i, ef);
    if (HasFatalFailure()) return;
    const std::vector<uint8_t> raw = test::raw_of(ef);
    bool touched = false;    // a byte of this frame was flipped or lost
    bool delimiter_ok = true;
    for (size_t k = 0; k < ef.size; ++k) {
      const uint64_t u = line.next();
      uint8_t b = ef.bytes[k];
      ++bytes;
      const bool flip = u % 1000 == 0;
      const bool drop = (u >> 16) % 1000 == 0;
      if (flip) {
        b ^= static_cast<uint8_t>(1u << ((u >> 40) & 7));
        ++flips;
      }
      if (drop) ++drops;
      if (flip || drop) {
        touched = true;
        if (k + 1 == ef.size) delimiter_ok = false;
      }
      if (drop || d.feed(b) != FeedResult::frame) continue;
      // A frame completes only at a 0x00, and the only 0x00 sent now is frame i's delimiter:
      // anything accepted must be frame i, byte for byte.
      const Frame& f = d.frame();
      got.assign(kHeaderSize + f.payload_size + kCrcSize, 0);
      write_header(f.header, got.data());
      std::memcpy(got.data() + kHeaderSize, f.payload, f.payload_size);
      for (size_t c = 0; c < 4; ++c)
        got[kHeaderSize + f.payload_size + c] = static_cast<uint8_t>(f.crc >> (8 * c));
      if (f.header.seq != i || got != raw) {
        ++corrupted_accepted;
        continue;
      }
      ++delivered;
      if (!touched && prev_delimiter_ok) ++intact_delivered;
    }
    if (!touched && prev_delimiter_ok) ++intact;
    prev_delimiter_ok = delimiter_ok;
  }
  std::printf("fuzz: %u frames, %llu bytes, %llu flips, %llu drops; %llu delivered, %llu intact\n",
              kFrames, static_cast<unsigned long long>(bytes), static_cast<unsigned long long>(flips),
              static_cast<unsigned long long>(drops), static_cast<unsigned long long>(delivered),
              static_cast<unsigned long long>(intact));
  EXPECT_EQ(corrupted_accepted, 0u);
  // The faults really happened at the intended rates (1/1000 each, within 3 %).
  EXPECT_NEAR(static_cast<double>(flips) / static_cast<double>(bytes), 1e-3, 3e-5);
  EXPECT_NEAR(static_cast<double>(drops) / static_cast<double>(bytes), 1e-3, 3e-5);
  // Every intact frame was delivered, and no other frame was.
  EXPECT_EQ(intact_delivered, intact);
  EXPECT_EQ(delivered, intact);
  EXPECT_EQ(d.counters().frames_ok, delivered);
  EXPECT_GT(d.counters().crc_errors, 0u);
  EXPECT_GT(d.counters().short_frames, 0u);
}

}  // namespace
}  // namespace ahrs::protocol
