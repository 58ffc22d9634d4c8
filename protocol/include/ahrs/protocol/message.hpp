// Typed messages to and from frames. A message struct M (msg_*.hpp) declares kName, kType,
// kKinds and fields(); these templates do the rest:
//
//   EncodedFrame out;
//   if (encode_request(Ping{}, session, seq, out) != Status::ok) ...;  uart.write(out.bytes, out.size)
//
//   if (decoder.feed(b) == FeedResult::frame && frame_is<PingReply>(decoder.frame().header)) {
//     PingReply r;
//     if (decode_message(decoder.frame(), r) == Status::ok) ...
//   }
//
// To handle every message of a frame at once, see dispatch() in registry.hpp.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/protocol/codec.hpp"
#include "ahrs/protocol/frame.hpp"

namespace ahrs::protocol {

// Encodes only the payload (no header, CRC or stuffing) into buf; len = bytes written.
template <class M>
[[nodiscard]] Status encode_payload(const M& m, uint8_t* buf, size_t cap, size_t& len) {
  Writer w(buf, cap);
  M::fields(w, m);
  len = w.status() == Status::ok ? w.size() : 0;
  return w.status();
}

// Decodes a payload of exactly n bytes into m. On failure m may be partly written and *err
// (when given) says which field failed and where.
template <class M>
[[nodiscard]] Status decode_payload(const uint8_t* p, size_t n, M& m, DecodeError* err = nullptr) {
  Reader r(p, n);
  M::fields(r, m);
  const Status s = r.finish();
  if (err != nullptr) *err = r.error();
  return s;
}

// True when a frame with this header is an M (type and kind).
template <class M>
constexpr bool frame_is(const FrameHeader& h) {
  return h.type == M::kType && is_valid(h.kind) && (M::kKinds & kind_bit(h.kind)) != 0;
}

// The complete frame (stuffed, with delimiter) for m sent as `kind`. bad_kind when M may not be
// sent as that kind; the Writer's error when a field is invalid (bad_value, not_finite,
// bad_string, bad_count, payload_too_large); buffer_too_small for a too small out.
template <class M>
[[nodiscard]] Status encode_message(const M& m, Kind kind, uint32_t session, uint32_t seq,
                                    uint8_t* out, size_t cap, size_t& out_len) {
  out_len = 0;
  if (!is_valid(kind) || (M::kKinds & kind_bit(kind)) == 0) return Status::bad_kind;
  uint8_t raw[kMaxRawFrame];
  FrameHeader h;
  h.type = M::kType;
  h.kind = kind;
  h.session = session;
  h.seq = seq;
  write_header(h, raw);
  Writer w(raw + kHeaderSize, kMaxPayload);
  M::fields(w, m);
  if (w.status() != Status::ok) return w.status();
  return finish_frame(raw, w.size(), out, cap, out_len);
}

template <class M>
[[nodiscard]] Status encode_message(const M& m, Kind kind, uint32_t session, uint32_t seq,
                                    EncodedFrame& out) {
  return encode_message(m, kind, session, seq, out.bytes, sizeof out.bytes, out.size);
}

// Host: a request in `session` with the host's next sequence number.
template <class M>
[[nodiscard]] Status encode_request(const M& m, uint32_t session, uint32_t seq,
                                    EncodedFrame& out) {
  static_assert((M::kKinds & kAsRequest) != 0, "this message is not a request");
  return encode_message(m, Kind::request, session, seq, out);
}

// Board: the reply to `request`, echoing its session and seq.
template <class M>
[[nodiscard]] Status encode_reply(const M& m, const FrameHeader& request, EncodedFrame& out) {
  static_assert((M::kKinds & kAsReply) != 0, "this message is not a reply");
  return encode_message(m, Kind::reply, request.session, request.seq, out);
}

// Board: an unsolicited event in the current session (0 before any hello), seq = the board's
// event counter (+1 per event frame, so the host sees lost events).
template <class M>
[[nodiscard]] Status encode_event(const M& m, uint32_t session, uint32_t seq, EncodedFrame& out) {
  static_assert((M::kKinds & kAsEvent) != 0, "this message is not an event");
  return encode_message(m, Kind::event, session, seq, out);
}

// Decodes a frame into m. wrong_message when the frame is not an M (type or kind).
template <class M>
[[nodiscard]] Status decode_message(const Frame& f, M& m, DecodeError* err = nullptr) {
  if (!frame_is<M>(f.header)) {
    if (err != nullptr) *err = DecodeError{Status::wrong_message, kNoOffset, ""};
    return Status::wrong_message;
  }
  return decode_payload(f.payload, f.payload_size, m, err);
}

// The nack code a board answers for a request it could not decode.
constexpr ErrorCode nack_code(Status s) {
  switch (s) {
    case Status::ok: return ErrorCode::ok;
    case Status::truncated:
    case Status::trailing_bytes:
    case Status::payload_too_large: return ErrorCode::bad_length;
    case Status::bad_version: return ErrorCode::unsupported_version;
    case Status::unknown_message:
    case Status::wrong_message:
    case Status::bad_kind: return ErrorCode::unknown_message;
    default: return ErrorCode::bad_value;
  }
}

}  // namespace ahrs::protocol
