// CRC-32C and COBS against published vectors and by property (round trip, no zero, size bound).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "ahrs/protocol/cobs.hpp"
#include "ahrs/protocol/crc32c.hpp"
#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::Rng;

TEST(Crc32c, CheckValueOf123456789) {
  const char* s = "123456789";
  EXPECT_EQ(crc32c(reinterpret_cast<const uint8_t*>(s), 9), 0xE3069283u);
  EXPECT_EQ(kCrc32cCheck, 0xE3069283u);
}

// RFC 3720 (iSCSI), appendix B.4.
TEST(Crc32c, Rfc3720Vectors) {
  std::vector<uint8_t> zeros(32, 0x00), ones(32, 0xff), up(32), down(32);
  for (int i = 0; i < 32; ++i) {
    up[i] = static_cast<uint8_t>(i);
    down[i] = static_cast<uint8_t>(31 - i);
  }
  EXPECT_EQ(crc32c(zeros.data(), 32), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones.data(), 32), 0x62A8AB43u);
  EXPECT_EQ(crc32c(up.data(), 32), 0x46DD794Eu);
  EXPECT_EQ(crc32c(down.data(), 32), 0x113FDB5Cu);
}

TEST(Crc32c, EmptyIsZeroAndPiecesChain) {
  EXPECT_EQ(crc32c(nullptr, 0), 0u);
  Rng r(1);
  std::vector<uint8_t> buf(1000);
  for (auto& b : buf) b = static_cast<uint8_t>(r.next());
  const uint32_t whole = crc32c(buf.data(), buf.size());
  for (size_t cut : {size_t{0}, size_t{1}, size_t{3}, size_t{500}, size_t{999}, size_t{1000}}) {
    const uint32_t a = crc32c(buf.data(), cut);
    EXPECT_EQ(crc32c(buf.data() + cut, buf.size() - cut, a), whole) << "cut at " << cut;
  }
}

TEST(Crc32c, EverySingleBitFlipChangesIt) {
  std::vector<uint8_t> buf(272);
  for (size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<uint8_t>(i * 7);
  const uint32_t ref = crc32c(buf.data(), buf.size());
  for (size_t bit = 0; bit < buf.size() * 8; ++bit) {
    buf[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    ASSERT_NE(crc32c(buf.data(), buf.size()), ref) << "bit " << bit;
    buf[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
  }
}

TEST(Crc32c, SampleIsTwelveLittleEndianBytes) {
  const int16_t mag[3] = {-6720, 1985, -1012};
  const int16_t acc[3] = {102, -1180, 3905};
  uint8_t b[12];
  for (int i = 0; i < 3; ++i) {
    b[2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(mag[i]) & 0xff);
    b[2 * i + 1] = static_cast<uint8_t>(static_cast<uint16_t>(mag[i]) >> 8);
    b[6 + 2 * i] = static_cast<uint8_t>(static_cast<uint16_t>(acc[i]) & 0xff);
    b[6 + 2 * i + 1] = static_cast<uint8_t>(static_cast<uint16_t>(acc[i]) >> 8);
  }
  EXPECT_EQ(b[0], 0xc0);  // -6720 = 0xe5c0
  EXPECT_EQ(b[1], 0xe5);
  EXPECT_EQ(crc32c_sample(0, mag, acc), crc32c(b, 12));
  EXPECT_EQ(crc32c_sample(crc32c_sample(0, mag, acc), acc, mag),
            crc32c(b, 6, crc32c(b + 6, 6, crc32c(b, 12))));
}

std::vector<uint8_t> encode(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(cobs_max_encoded(in.size()));
  size_t n = 0;
  EXPECT_EQ(cobs_encode(in.data(), in.size(), out.data(), out.size(), n), Status::ok);
  out.resize(n);
  return out;
}

std::vector<uint8_t> run(int from, int to) {
  std::vector<uint8_t> v;
  for (int i = from; i <= to; ++i) v.push_back(static_cast<uint8_t>(i));
  return v;
}

std::vector<uint8_t> cat(std::vector<uint8_t> a, const std::vector<uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The examples of the COBS paper and its usual presentations, including the 254-byte edges.
TEST(Cobs, KnownVectors) {
  using V = std::vector<uint8_t>;
  EXPECT_EQ(encode(V{}), (V{0x01}));
  EXPECT_EQ(encode(V{0x00}), (V{0x01, 0x01}));
  EXPECT_EQ(encode(V{0x00, 0x00}), (V{0x01, 0x01, 0x01}));
  EXPECT_EQ(encode(V{0x11, 0x22, 0x00, 0x33}), (V{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(encode(V{0x11, 0x00, 0x00, 0x00}), (V{0x02, 0x11, 0x01, 0x01, 0x01}));
  EXPECT_EQ(encode(run(1, 254)), cat(V{0xff}, run(1, 254)));
  EXPECT_EQ(encode(cat(V{0x00}, run(1, 254))), cat(V{0x01, 0xff}, run(1, 254)));
  EXPECT_EQ(encode(run(1, 255)), cat(cat(V{0xff}, run(1, 254)), V{0x02, 0xff}));
  EXPECT_EQ(encode(cat(run(2, 255), V{0x00})), cat(cat(V{0xff}, run(2, 255)), V{0x01, 0x01}));
  EXPECT_EQ(encode(cat(run(3, 255), V{0x00, 0x01})),
            cat(cat(V{0xfe}, run(3, 255)), V{0x02, 0x01}));
}

TEST(Cobs, RoundTripEveryLengthNoZeroWithinBound) {
  Rng r(7);
  for (size_t n = 0; n <= 800; ++n) {
    std::vector<uint8_t> in(n);
    // Mix of dense zeros, no zeros at all (long blocks) and random bytes.
    for (auto& b : in) {
      const uint32_t mode = static_cast<uint32_t>(n % 3);
      b = mode == 0 ? static_cast<uint8_t>(r.below(3)) : mode == 1 ? static_cast<uint8_t>(1 + r.below(255))
                                                                   : static_cast<uint8_t>(r.next());
    }
    const std::vector<uint8_t> enc = encode(in);
    ASSERT_LE(enc.size(), cobs_max_encoded(n)) << n;
    for (uint8_t b : enc) ASSERT_NE(b, 0) << n;
    std::vector<uint8_t> dec(n + 1);
    size_t m = 0;
    ASSERT_EQ(cobs_decode(enc.data(), enc.size(), dec.data(), dec.size(), m), Status::ok) << n;
    dec.resize(m);
    ASSERT_EQ(dec, in) << n;
  }
}

TEST(Cobs, DecodeAcceptsNonCanonicalTrailingBlock) {
  std::vector<uint8_t> in = cat(std::vector<uint8_t>{0xff}, run(1, 254));
  in.push_back(0x01);  // an empty final block, as some encoders emit
  std::vector<uint8_t> out(300);
  size_t n = 0;
  ASSERT_EQ(cobs_decode(in.data(), in.size(), out.data(), out.size(), n), Status::ok);
  out.resize(n);
  EXPECT_EQ(out, run(1, 254));
}

TEST(Cobs, DecodeRejectsZerosAndOverruns) {
  std::vector<uint8_t> out(16);
  size_t n = 99;
  const uint8_t zero_inside[] = {0x03, 0x11, 0x00};
  EXPECT_EQ(cobs_decode(zero_inside, 3, out.data(), out.size(), n), Status::cobs_error);
  EXPECT_EQ(n, 0u);
  const uint8_t overrun[] = {0x05, 0x11, 0x22};
  EXPECT_EQ(cobs_decode(overrun, 3, out.data(), out.size(), n), Status::cobs_error);
  const uint8_t code_zero[] = {0x00};
  EXPECT_EQ(cobs_decode(code_zero, 1, out.data(), out.size(), n), Status::cobs_error);
  const uint8_t fine[] = {0x05, 1, 2, 3, 4};
  EXPECT_EQ(cobs_decode(fine, 5, out.data(), 3, n), Status::buffer_too_small);
  EXPECT_EQ(n, 0u);
}

TEST(Cobs, EncodeRefusesSmallBuffer) {
  const std::vector<uint8_t> in = run(1, 100);
  std::vector<uint8_t> out(100);  // needs 101
  size_t n = 5;
  EXPECT_EQ(cobs_encode(in.data(), in.size(), out.data(), out.size(), n), Status::buffer_too_small);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(cobs_encode(in.data(), in.size(), out.data(), 0, n), Status::buffer_too_small);
  const std::vector<uint8_t> zeros(10, 0);
  EXPECT_EQ(cobs_encode(zeros.data(), zeros.size(), out.data(), 10, n), Status::buffer_too_small);
  EXPECT_EQ(cobs_encode(zeros.data(), zeros.size(), out.data(), 11, n), Status::ok);
  EXPECT_EQ(n, 11u);
}

TEST(Cobs, MaxEncodedBound) {
  EXPECT_EQ(cobs_max_encoded(0), 1u);
  EXPECT_EQ(cobs_max_encoded(254), 255u);
  EXPECT_EQ(cobs_max_encoded(255), 257u);
  EXPECT_EQ(cobs_max_encoded(272), 274u);
}

}  // namespace
}  // namespace ahrs::protocol
