#include "ahrs/protocol/frame.hpp"

#include "ahrs/protocol/crc32c.hpp"

namespace ahrs::protocol {
namespace {

void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24;
}

}  // namespace

void write_header(const FrameHeader& h, uint8_t* out12) {
  out12[0] = h.version;
  out12[1] = static_cast<uint8_t>(h.type);
  out12[2] = static_cast<uint8_t>(h.kind);
  out12[3] = h.flags;
  put_u32(out12 + 4, h.session);
  put_u32(out12 + 8, h.seq);
}

FrameHeader read_header(const uint8_t* in12) {
  FrameHeader h;
  h.version = in12[0];
  h.type = static_cast<MsgType>(in12[1]);
  h.kind = static_cast<Kind>(in12[2]);
  h.flags = in12[3];
  h.session = get_u32(in12 + 4);
  h.seq = get_u32(in12 + 8);
  return h;
}

Status finish_frame(uint8_t (&raw)[kMaxRawFrame], size_t n, uint8_t* out, size_t cap,
                    size_t& out_len) {
  out_len = 0;
  if (n > kMaxPayload) return Status::payload_too_large;
  const size_t body = kHeaderSize + n;
  put_u32(raw + body, crc32c(raw, body));
  if (cap < 1) return Status::buffer_too_small;
  size_t stuffed = 0;
  const Status s = cobs_encode(raw, body + kCrcSize, out, cap - 1, stuffed);
  if (s != Status::ok) return s;
  out[stuffed] = kDelimiter;
  out_len = stuffed + 1;
  return Status::ok;
}

Status encode_frame(const FrameHeader& h, const uint8_t* payload, size_t n, uint8_t* out,
                    size_t cap, size_t& out_len) {
  out_len = 0;
  if (!is_valid(h.kind) || h.flags != 0) return Status::bad_header;
  if (n > kMaxPayload) return Status::payload_too_large;
  uint8_t raw[kMaxRawFrame];
  write_header(h, raw);
  for (size_t i = 0; i < n; ++i) raw[kHeaderSize + i] = payload[i];
  return finish_frame(raw, n, out, cap, out_len);
}

Status encode_frame(const FrameHeader& h, const uint8_t* payload, size_t n, EncodedFrame& out) {
  return encode_frame(h, payload, n, out.bytes, sizeof out.bytes, out.size);
}

void FrameDecoder::reset() {
  len_ = 0;
  raw_bytes_ = 0;
  remaining_ = 0;
  zero_pending_ = false;
  full_block_ = false;
  state_ = State::code;
}

bool FrameDecoder::append(uint8_t b) {
  if (len_ >= kMaxRawFrame) return false;
  buf_[len_++] = b;
  return true;
}

FeedResult FrameDecoder::reject(Status why, uint32_t& counter) {
  ++counter;
  counters_.garbage_bytes += static_cast<uint32_t>(raw_bytes_);
  last_error_ = why;
  reset();
  return FeedResult::error;
}

FeedResult FrameDecoder::end_of_frame() {
  // The implied zero of the last block is not part of the frame.
  if (len_ < kMinRawFrame) return reject(Status::short_frame, counters_.short_frames);
  const size_t body = len_ - kCrcSize;
  const uint32_t crc = get_u32(buf_ + body);
  if (crc32c(buf_, body) != crc) return reject(Status::crc_mismatch, counters_.crc_errors);
  const FrameHeader h = read_header(buf_);
  // The 12 header bytes keep this layout in every version, so a frame of another version can
  // still be answered (nack unsupported_version) in its session and seq.
  if (h.version != kProtocolVersion) {
    frame_ = Frame{h, buf_ + kHeaderSize, body - kHeaderSize, crc};
    return reject(Status::bad_version, counters_.bad_version);
  }
  if (!is_valid(h.kind) || h.flags != 0) return reject(Status::bad_header, counters_.bad_header);
  frame_ = Frame{h, buf_ + kHeaderSize, body - kHeaderSize, crc};
  ++counters_.frames_ok;
  last_error_ = Status::ok;
  reset();
  return FeedResult::frame;
}

FeedResult FrameDecoder::feed(uint8_t byte) {
  if (byte == kDelimiter) {
    switch (state_) {
      case State::discard:  // the oversize frame was already counted
        reset();
        return FeedResult::none;
      case State::data:  // the block promised more bytes: a byte was lost or the frame cut
        return reject(Status::short_frame, counters_.short_frames);
      case State::code:
        if (raw_bytes_ == 0) {
          ++counters_.empty_frames;
          return FeedResult::none;
        }
        return end_of_frame();
    }
  }
  if (state_ == State::discard) {
    ++counters_.garbage_bytes;
    return FeedResult::none;
  }
  ++raw_bytes_;
  if (state_ == State::code) {
    if (zero_pending_ && !append(0)) return oversized();
    zero_pending_ = false;
    full_block_ = byte == 0xff;
    remaining_ = static_cast<uint8_t>(byte - 1u);
    if (remaining_ == 0) {
      zero_pending_ = !full_block_;
    } else {
      state_ = State::data;
    }
    return FeedResult::none;
  }
  // State::data
  if (!append(byte)) return oversized();
  if (--remaining_ == 0) {
    zero_pending_ = !full_block_;
    state_ = State::code;
  }
  return FeedResult::none;
}

FeedResult FrameDecoder::oversized() {
  const FeedResult r = reject(Status::oversize, counters_.oversize);
  state_ = State::discard;  // drop the rest of this frame up to its delimiter
  return r;
}

}  // namespace ahrs::protocol
