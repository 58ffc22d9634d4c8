// libFuzzer: bytes from the serial line through COBS and the frame decoder, and each frame
// through message dispatch. Properties checked (a failure aborts, which libFuzzer reports):
//  - COBS: decode(encode(x)) == x for the input itself;
//  - a frame the decoder accepts, encoded again with encode_frame, decodes to the same header
//    and payload;
//  - a message dispatch accepts, encoded again, decodes to a message that encodes the same.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "ahrs/protocol/protocol.hpp"

namespace proto = ahrs::protocol;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

struct RoundTrip {
  template <class M>
  void operator()(const M& m, const proto::FrameHeader&) {
    uint8_t a[proto::kMaxRawFrame], b[proto::kMaxRawFrame];
    size_t na = 0, nb = 0;
    check(proto::encode_payload(m, a, sizeof a, na) == proto::Status::ok);
    M again{};
    check(proto::decode_payload(a, na, again) == proto::Status::ok);
    check(proto::encode_payload(again, b, sizeof b, nb) == proto::Status::ok);
    check(na == nb && std::memcmp(a, b, na) == 0);
  }
};

void cobs_round_trip(const uint8_t* data, size_t size) {
  if (size > 1024) size = 1024;
  std::vector<uint8_t> enc(proto::cobs_max_encoded(size)), dec(size + 1);
  size_t ne = 0, nd = 0;
  check(proto::cobs_encode(data, size, enc.data(), enc.size(), ne) == proto::Status::ok);
  for (size_t i = 0; i < ne; ++i) check(enc[i] != 0);
  check(proto::cobs_decode(enc.data(), ne, dec.data(), dec.size(), nd) == proto::Status::ok);
  check(nd == size && (size == 0 || std::memcmp(dec.data(), data, size) == 0));
  // Decoding arbitrary bytes must stay within the buffer, whatever it returns.
  size_t junk = 0;
  (void)proto::cobs_decode(data, size, dec.data(), dec.size(), junk);
  check(junk <= dec.size());
}

void frame_round_trip(const proto::Frame& f) {
  proto::EncodedFrame ef;
  check(proto::encode_frame(f.header, f.payload, f.payload_size, ef) == proto::Status::ok);
  proto::FrameDecoder d;
  proto::FeedResult last = proto::FeedResult::none;
  for (size_t i = 0; i < ef.size; ++i) last = d.feed(ef.bytes[i]);
  check(last == proto::FeedResult::frame);
  const proto::Frame& g = d.frame();
  // An empty payload may be a null pointer, which memcmp must not be given even for 0 bytes.
  check(g.payload_size == f.payload_size && g.crc == f.crc &&
        (f.payload_size == 0 || std::memcmp(g.payload, f.payload, f.payload_size) == 0));
  uint8_t h1[proto::kHeaderSize], h2[proto::kHeaderSize];
  proto::write_header(f.header, h1);
  proto::write_header(g.header, h2);
  check(std::memcmp(h1, h2, sizeof h1) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cobs_round_trip(data, size);
  proto::FrameDecoder d;
  RoundTrip handler;
  for (size_t i = 0; i < size; ++i) {
    if (d.feed(data[i]) != proto::FeedResult::frame) continue;
    const proto::Frame f = d.frame();
    std::vector<uint8_t> payload(f.payload, f.payload + f.payload_size);
    proto::Frame copy = f;
    copy.payload = payload.data();
    frame_round_trip(copy);
    proto::DecodeError err{};
    (void)proto::dispatch(copy, handler, &err);
  }
  return 0;
}
