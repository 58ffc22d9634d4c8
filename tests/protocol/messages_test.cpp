// Typed messages: round trip of every registered message with random valid content, every kind
// rule, and the field checks of the encoder and decoder (lengths, enums, bools, floats,
// strings, list counts) with the offset a nack reports.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <string>

#include "field_text.hpp"
#include "message_ops.hpp"
#include "test_util.hpp"

namespace ahrs::protocol {
namespace {

using test::Rng;

constexpr uint32_t kSession = 0xdeadbeef;

std::map<std::string, std::string> as_map(const test::Values& v) {
  return std::map<std::string, std::string>(v.begin(), v.end());
}

TEST(Messages, EveryMessageRoundTripsThroughFramesWithRandomContent) {
  Rng r(2024);
  const auto& ops = test::all_message_ops();
  for (const auto& op : ops) {
    SCOPED_TRACE(op.name);
    for (int trial = 0; trial < 200; ++trial) {
      for (Kind k : {Kind::request, Kind::reply, Kind::event}) {
        if ((op.kinds & kind_bit(k)) == 0) continue;
        const uint32_t seq = static_cast<uint32_t>(r.next());
        EncodedFrame ef;
        std::vector<uint8_t> payload;
        test::Values sent;
        ASSERT_EQ(op.random(r, k, kSession, seq, ef, payload, sent), Status::ok);
        ASSERT_LE(ef.size, kMaxEncodedFrame);
        FrameDecoder d;
        int frames = 0;
        for (size_t i = 0; i < ef.size; ++i) {
          if (d.feed(ef.bytes[i]) != FeedResult::frame) continue;
          ++frames;
          std::string name;
          test::Values got;
          FrameHeader h;
          ASSERT_EQ(test::dispatch_values(d.frame(), name, got, h), Status::ok);
          EXPECT_EQ(name, op.name);
          EXPECT_EQ(got, sent);
          EXPECT_EQ(h.kind, k);
          EXPECT_EQ(h.seq, seq);
          EXPECT_EQ(h.session, kSession);
          EXPECT_EQ(std::vector<uint8_t>(d.frame().payload, d.frame().payload + d.frame().payload_size), payload);
          // What was decoded, written as text and encoded again, gives the same bytes.
          EncodedFrame again;
          test::Values v2;
          ASSERT_EQ(op.encode_text(as_map(got), k, kSession, seq, again, v2), "");
          ASSERT_EQ(test::bytes_of(again), test::bytes_of(ef));
        }
        ASSERT_EQ(frames, 1);
        EXPECT_EQ(std::string(message_name(op.type, k)), op.name);
      }
    }
  }
  EXPECT_EQ(ops.size(), AllMessages::size);
  EXPECT_GE(ops.size(), 29u);
}

TEST(Messages, KindsAreEnforced) {
  EncodedFrame ef;
  // A hello sent as a reply, an info sent as a request: refused by the encoder.
  EXPECT_EQ(encode_message(Hello{}, Kind::reply, kSession, 1, ef), Status::bad_kind);
  EXPECT_EQ(encode_message(Info{}, Kind::request, kSession, 1, ef), Status::bad_kind);
  EXPECT_EQ(encode_message(RawSample{}, Kind::request, kSession, 1, ef), Status::bad_kind);
  EXPECT_EQ(ef.size, 0u);
  // A frame of another message type or kind does not decode as this one.
  ASSERT_EQ(encode_request(Hello{}, kSession, 1, ef), Status::ok);
  FrameDecoder d;
  for (size_t i = 0; i + 1 < ef.size; ++i) ASSERT_EQ(d.feed(ef.bytes[i]), FeedResult::none);
  ASSERT_EQ(d.feed(ef.bytes[ef.size - 1]), FeedResult::frame);
  Info info;
  DecodeError err;
  EXPECT_EQ(decode_message(d.frame(), info, &err), Status::wrong_message);
  EXPECT_EQ(err.status, Status::wrong_message);
  Ping ping;
  EXPECT_EQ(decode_message(d.frame(), ping), Status::wrong_message);
  Hello hello;
  EXPECT_EQ(decode_message(d.frame(), hello), Status::ok);
}

TEST(Messages, UnknownTypeOrKindIsReportedByDispatch) {
  FrameHeader h;
  h.type = MsgType{0x6e};  // a reserved number
  h.session = kSession;
  EncodedFrame ef;
  ASSERT_EQ(encode_frame(h, nullptr, 0, ef), Status::ok);
  FrameDecoder d;
  int frames = 0;
  for (size_t i = 0; i < ef.size; ++i)
    if (d.feed(ef.bytes[i]) == FeedResult::frame) {
      ++frames;
      std::string name;
      test::Values values;
      FrameHeader got;
      EXPECT_EQ(test::dispatch_values(d.frame(), name, values, got), Status::unknown_message);
      EXPECT_EQ(name, "");
    }
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(nack_code(Status::unknown_message), ErrorCode::unknown_message);
  EXPECT_STREQ(message_name(MsgType{0x6e}, Kind::request), "unknown");
  EXPECT_STREQ(message_name(msg_type::ping, Kind::event), "unknown");
  EXPECT_STREQ(message_name(msg_type::hello, Kind::reply), "info");
}

template <class M>
DecodeError decode_bytes(const std::vector<uint8_t>& p) {
  M m{};
  DecodeError e;
  const Status s = decode_payload(p.data(), p.size(), m, &e);
  EXPECT_EQ(s, e.status);
  return e;
}

template <class M>
std::vector<uint8_t> payload_of(const M& m) {
  std::vector<uint8_t> p(kMaxPayload);
  size_t n = 0;
  EXPECT_EQ(encode_payload(m, p.data(), p.size(), n), Status::ok);
  p.resize(n);
  return p;
}

TEST(Codec, LittleEndianFieldByField) {
  SetSampleRate s;
  s.rate_hz = 0x1234;
  EXPECT_EQ(payload_of(s), (std::vector<uint8_t>{0x34, 0x12}));
  PingReply p;
  p.device_time_us = 0x0102030405060708ULL;
  EXPECT_EQ(payload_of(p), (std::vector<uint8_t>{8, 7, 6, 5, 4, 3, 2, 1}));
  HeadingStream h;
  h.enable = true;
  h.divider = 0xff01;
  h.reference = HeadingReference::true_north;
  h.declination_deg = -2.5f;  // 0xc0200000
  EXPECT_EQ(payload_of(h), (std::vector<uint8_t>{1, 0x01, 0xff, 1, 0x00, 0x00, 0x20, 0xc0}));
  Log l;
  l.level = LogLevel::error;
  l.code = 0x0203;
  std::strcpy(l.text, "hi");
  EXPECT_EQ(payload_of(l), (std::vector<uint8_t>{3, 0x03, 0x02, 2, 'h', 'i'}));
  RawSample r;
  r.mag[0] = -2;  // 0xfffe
  const std::vector<uint8_t> rp = payload_of(r);
  EXPECT_EQ(rp[12], 0xfe);
  EXPECT_EQ(rp[13], 0xff);
}

TEST(Codec, EveryShorterOrLongerPayloadIsRejected) {
  Rng r(5);
  for (const auto& op : test::all_message_ops()) {
    SCOPED_TRACE(op.name);
    EncodedFrame ef;
    std::vector<uint8_t> p;
    test::Values v;
    ASSERT_EQ(op.random(r, test::kind_of_first(op.kinds), kSession, 1, ef, p, v), Status::ok);
    for (size_t n = 0; n < p.size(); ++n) {
      const DecodeError e = op.decode_payload(std::vector<uint8_t>(p.begin(), p.begin() + static_cast<long>(n)));
      ASSERT_EQ(e.status, Status::truncated) << "length " << n;
      ASSERT_EQ(nack_code(e.status), ErrorCode::bad_length);
    }
    EXPECT_EQ(op.decode_payload(p).status, Status::ok);
    p.push_back(0x00);
    const DecodeError e = op.decode_payload(p);
    ASSERT_EQ(e.status, Status::trailing_bytes);
    EXPECT_EQ(e.offset, kNoOffset);
    EXPECT_EQ(nack_code(e.status), ErrorCode::bad_length);
  }
}

TEST(Codec, TruncationReportsTheFieldWhereItStopped) {
  CalStart c;
  std::vector<uint8_t> p = payload_of(c);
  p.resize(payload_offset(c, &c.seed) + 3);  // cut inside seed
  const DecodeError e = decode_bytes<CalStart>(p);
  EXPECT_EQ(e.status, Status::truncated);
  EXPECT_STREQ(e.field, "seed");
  EXPECT_EQ(e.offset, payload_offset(c, &c.seed));
}

TEST(Codec, BadEnumBoolFloatStringAndCountAreRejectedWithTheirOffset) {
  {  // enum out of range: CalProgress.phase = 6
    CalProgress m;
    std::vector<uint8_t> p = payload_of(m);
    const uint16_t at = payload_offset(m, &m.phase);
    EXPECT_EQ(at, 4u);
    p[at] = 6;
    const DecodeError e = decode_bytes<CalProgress>(p);
    EXPECT_EQ(e.status, Status::bad_value);
    EXPECT_EQ(e.offset, at);
    EXPECT_STREQ(e.field, "phase");
  }
  {  // bool 2
    RawStream m;
    std::vector<uint8_t> p = payload_of(m);
    p[0] = 2;
    const DecodeError e = decode_bytes<RawStream>(p);
    EXPECT_EQ(e.status, Status::bad_value);
    EXPECT_EQ(e.offset, 0u);
    EXPECT_EQ(nack_code(e.status), ErrorCode::bad_value);
  }
  {  // NaN and infinity in a float
    for (uint32_t bits : {0x7fc00000u, 0x7f800000u, 0xff800000u, 0x7f800001u}) {
      HeadingStream m;
      std::vector<uint8_t> p = payload_of(m);
      const uint16_t at = payload_offset(m, &m.declination_deg);
      for (int i = 0; i < 4; ++i) p[at + i] = static_cast<uint8_t>(bits >> (8 * i));
      const DecodeError e = decode_bytes<HeadingStream>(p);
      EXPECT_EQ(e.status, Status::not_finite) << std::hex << bits;
      EXPECT_EQ(e.offset, at);
    }
  }
  {  // string: length over the limit, and a NUL inside
    Log m;
    std::vector<uint8_t> p = {1, 0, 0, static_cast<uint8_t>(kLogTextMax + 1)};
    p.resize(p.size() + kLogTextMax + 1, 'x');
    EXPECT_EQ(decode_bytes<Log>(p).status, Status::bad_string);
    EXPECT_EQ(decode_bytes<Log>(p).offset, 3u);
    std::vector<uint8_t> q = {1, 0, 0, 3, 'a', 0, 'b'};
    EXPECT_EQ(decode_bytes<Log>(q).status, Status::bad_string);
    std::vector<uint8_t> ok = {1, 0, 0, 3, 'a', 'c', 'b'};
    Log l;
    ASSERT_EQ(decode_payload(ok.data(), ok.size(), l), Status::ok);
    EXPECT_STREQ(l.text, "acb");
    (void)m;
  }
  {  // list count over the capacity
    DatasetChunk m;
    std::vector<uint8_t> p = payload_of(m);  // count 0
    p[8] = kMaxChunkSamples + 1;
    p.resize(p.size() + 12u * (kMaxChunkSamples + 1), 1);
    const DecodeError e = decode_bytes<DatasetChunk>(p);
    EXPECT_EQ(e.status, Status::bad_count);
    EXPECT_EQ(e.offset, 9u);
  }
}

TEST(Codec, EncoderRefusesInvalidFields) {
  EncodedFrame ef;
  HeadingStream h;
  h.declination_deg = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(encode_request(h, kSession, 1, ef), Status::not_finite);
  h.declination_deg = std::numeric_limits<float>::infinity();
  EXPECT_EQ(encode_request(h, kSession, 1, ef), Status::not_finite);
  EXPECT_EQ(ef.size, 0u);
  CalProgress c;
  c.phase = static_cast<CalPhase>(9);
  EXPECT_EQ(encode_event(c, kSession, 1, ef), Status::bad_value);
  Nack n;
  n.code = static_cast<ErrorCode>(0x30);  // a gap in the code table
  EXPECT_EQ(encode_reply(n, FrameHeader{}, ef), Status::bad_value);
  Log l;
  std::memset(l.text, 'x', sizeof l.text);  // no terminator: 65 characters
  EXPECT_EQ(encode_event(l, kSession, 1, ef), Status::bad_string);
  l.text[kLogTextMax] = '\0';  // exactly 64: fine
  EXPECT_EQ(encode_event(l, kSession, 1, ef), Status::ok);
  DatasetChunk d;
  d.count = kMaxChunkSamples + 1;
  EXPECT_EQ(encode_reply(d, FrameHeader{}, ef), Status::bad_count);
  d.count = kMaxChunkSamples;
  EXPECT_EQ(encode_reply(d, FrameHeader{}, ef), Status::ok);
  // A payload buffer too small for the fields.
  uint8_t small[10];
  size_t len = 1;
  EXPECT_EQ(encode_payload(RawSample{}, small, sizeof small, len), Status::payload_too_large);
  EXPECT_EQ(len, 0u);
}

TEST(Codec, ReplyEchoesSessionAndSeq) {
  FrameHeader req;
  req.session = 0x01020304;
  req.seq = 0xa0b0c0d0;
  EncodedFrame ef;
  ASSERT_EQ(encode_reply(PingReply{}, req, ef), Status::ok);
  const std::vector<uint8_t> raw = test::raw_of(ef);
  const FrameHeader h = read_header(raw.data());
  EXPECT_EQ(h.session, req.session);
  EXPECT_EQ(h.seq, req.seq);
  EXPECT_EQ(h.kind, Kind::reply);
  EXPECT_EQ(h.type, msg_type::ping);
}

TEST(Codec, PayloadOffsetsOfNestedAndVariableFields) {
  Info info;
  EXPECT_EQ(payload_offset(info, &info.protocol_version), 0u);
  EXPECT_EQ(payload_offset(info, &info.slots[1].sequence), 49u);
  EXPECT_EQ(payload_offset(info, &info.serial), 53u);
  std::strcpy(info.serial, "ABC");
  EXPECT_EQ(payload_offset(info, &info.sensor_model), 57u);  // 53 + 1 + 3
  int unrelated = 0;
  EXPECT_EQ(payload_offset(info, &unrelated), kNoOffset);
  DatasetInfo di;
  EXPECT_EQ(payload_offset(di, &di.settings.seed), 20u + payload_offset(di.settings, &di.settings.seed));
  CalSet cs;
  EXPECT_EQ(payload_offset(cs, &cs.params.scale), 4u + 36u + 12u);
}

TEST(Types, ErrorCodesAndQualityBits) {
  std::set<std::string> texts, names;
  int valid = 0;
  for (int v = 0; v < 256; ++v) {
    const ErrorCode e = static_cast<ErrorCode>(v);
    if (!is_valid(e)) {
      EXPECT_STREQ(error_code_text(e), "unknown error code") << v;
      EXPECT_STREQ(error_code_name(e), "unknown") << v;
      EXPECT_EQ(quality_bit(e), 0u);
      continue;
    }
    ++valid;
    EXPECT_TRUE(texts.insert(error_code_text(e)).second) << "duplicate text for " << v;
    EXPECT_TRUE(names.insert(error_code_name(e)).second) << "duplicate name for " << v;
    if (v >= 0x40) {
      EXPECT_TRUE(is_quality_gate(e));
      EXPECT_EQ(quality_bit(e), 1u << (v - 0x40));
    } else {
      EXPECT_FALSE(is_quality_gate(e));
      EXPECT_EQ(quality_bit(e), 0u);
    }
  }
  EXPECT_EQ(valid, 15 + 8);
  EXPECT_EQ(quality_bit(ErrorCode::coverage), 1u << 4);
  for (int s = 0; s <= static_cast<int>(Status::bad_header); ++s)
    EXPECT_STRNE(status_text(static_cast<Status>(s)), "unknown status") << s;
  EXPECT_EQ(nack_code(Status::truncated), ErrorCode::bad_length);
  EXPECT_EQ(nack_code(Status::not_finite), ErrorCode::bad_value);
  EXPECT_EQ(nack_code(Status::bad_string), ErrorCode::bad_value);
  EXPECT_EQ(nack_code(Status::bad_version), ErrorCode::unsupported_version);
}

TEST(Types, MaxPayloadsFitAndChunkIsTheLargest) {
  EXPECT_EQ(max_payload_size<DatasetChunk>(), 9u + 12u * kMaxChunkSamples);
  EXPECT_LE(max_payload_size<DatasetChunk>(), kMaxPayload);
  EXPECT_EQ(max_payload_size<Ping>(), 0u);
  EXPECT_EQ(max_payload_size<Info>(), 53u + 25u + 25u);
}

}  // namespace
}  // namespace ahrs::protocol
