// Frames on the serial line (PROTOCOL.md "Framing"):
//
//   COBS( header[12] | payload[0..256] | crc32c[4] ) 0x00
//
// header: version u8, type u8, kind u8, flags u8 (0), session u32, seq u32, all little-endian;
// the CRC-32C covers header and payload and is sent little-endian. FrameDecoder needs only the
// bytes and its own state (as gpsd's lexer): it resynchronises at the next 0x00 after garbage,
// lost bytes or a lost delimiter, and counts what it rejected.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/protocol/cobs.hpp"
#include "ahrs/protocol/status.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

inline constexpr uint8_t kProtocolVersion = 1;
inline constexpr size_t kHeaderSize = 12;
inline constexpr size_t kCrcSize = 4;
inline constexpr size_t kMaxPayload = 256;
inline constexpr size_t kMinRawFrame = kHeaderSize + kCrcSize;               // 16
inline constexpr size_t kMaxRawFrame = kHeaderSize + kMaxPayload + kCrcSize;  // 272
// Stuffed bytes plus the 0x00 delimiter: the most a frame ever occupies on the line.
inline constexpr size_t kMaxEncodedFrame = cobs_max_encoded(kMaxRawFrame) + 1;  // 275
inline constexpr uint8_t kDelimiter = 0x00;
inline constexpr uint32_t kNoSession = 0;  // session id 0: no session open

struct FrameHeader {
  uint8_t version = kProtocolVersion;
  MsgType type{};  // 0x00: never a valid type
  Kind kind = Kind::request;
  uint8_t flags = 0;  // reserved: sent as 0, a frame with any bit set is rejected
  uint32_t session = kNoSession;
  uint32_t seq = 0;
};

// A decoded frame. payload points into the decoder's buffer: valid until the next feed().
struct Frame {
  FrameHeader header;
  const uint8_t* payload = nullptr;
  size_t payload_size = 0;
  uint32_t crc = 0;  // the frame's CRC-32C: a fingerprint of header and payload
};

// A complete frame as sent: stuffed bytes and the final 0x00.
struct EncodedFrame {
  uint8_t bytes[kMaxEncodedFrame];
  size_t size = 0;
};

// Writes header + payload + CRC, COBS-stuffs them and appends the delimiter into out.
// payload_too_large when n > kMaxPayload, bad_header for an undefined kind or non-zero flags,
// buffer_too_small when cap is too small (out_len is then 0).
[[nodiscard]] Status encode_frame(const FrameHeader& h, const uint8_t* payload, size_t n,
                                  uint8_t* out, size_t cap, size_t& out_len);
[[nodiscard]] Status encode_frame(const FrameHeader& h, const uint8_t* payload, size_t n,
                                  EncodedFrame& out);

// Finishes a frame whose header and payload are already in raw[0 .. kHeaderSize + n): appends
// the CRC and stuffs into out. Lets message encoders write their payload in place.
[[nodiscard]] Status finish_frame(uint8_t (&raw)[kMaxRawFrame], size_t n, uint8_t* out,
                                  size_t cap, size_t& out_len);

// Header fields to and from their 12 little-endian bytes.
void write_header(const FrameHeader& h, uint8_t* out12);
FrameHeader read_header(const uint8_t* in12);

// What the decoder rejected since reset (saturating at 2^32 - 1 is not needed: a 32-bit counter
// takes years to wrap at 115200 baud).
struct DecoderCounters {
  uint32_t frames_ok = 0;      // frames delivered (CRC and header valid)
  uint32_t crc_errors = 0;     // CRC-32C mismatch
  uint32_t oversize = 0;       // more than kMaxRawFrame bytes before a delimiter
  uint32_t short_frames = 0;   // under 16 bytes, or a COBS block cut short by a delimiter
  uint32_t bad_version = 0;    // valid frame, unknown protocol version (still delivered as error)
  uint32_t bad_header = 0;     // valid frame, undefined kind or reserved flags set
  uint32_t garbage_bytes = 0;  // bytes (not delimiters) that did not end in a delivered frame
  uint32_t empty_frames = 0;   // delimiters with nothing before them (harmless, used to resync)
};

enum class FeedResult : uint8_t {
  none = 0,   // byte consumed, no frame complete
  frame = 1,  // frame() holds a valid frame
  error = 2,  // a frame was rejected; last_error() says why
};

// Push-style decoder: one byte in, at most one result out. No heap, 272-byte buffer.
class FrameDecoder {
 public:
  enum class State : uint8_t {
    code = 0,     // expecting a COBS code byte (or the delimiter)
    data = 1,     // inside a block, `remaining` data bytes to go
    discard = 2,  // after an oversize frame: dropping bytes until the next delimiter
  };

  [[nodiscard]] FeedResult feed(uint8_t byte);

  // The last frame delivered. After FeedResult::error with bad_version, frame() also holds the
  // rejected frame, so the board can answer nack unsupported_version to its session and seq.
  const Frame& frame() const { return frame_; }
  Status last_error() const { return last_error_; }
  const DecoderCounters& counters() const { return counters_; }
  State state() const { return state_; }
  // Bytes of the frame being assembled (after unstuffing).
  size_t pending() const { return len_; }

  // Forgets any partial frame (counters are kept; reset_counters() clears them).
  void reset();
  void reset_counters() { counters_ = DecoderCounters{}; }

 private:
  FeedResult reject(Status why, uint32_t& counter);
  FeedResult end_of_frame();
  FeedResult oversized();
  bool append(uint8_t b);

  uint8_t buf_[kMaxRawFrame] = {};
  size_t len_ = 0;          // bytes unstuffed so far
  size_t raw_bytes_ = 0;    // stuffed bytes seen since the last delimiter
  uint8_t remaining_ = 0;   // data bytes left in the current block
  bool zero_pending_ = false;  // the block just ended implies a 0x00 (unless the frame ends)
  bool full_block_ = false;    // current block has code 0xff: no implied zero after it
  State state_ = State::code;
  Status last_error_ = Status::ok;
  Frame frame_{};
  DecoderCounters counters_{};
};

}  // namespace ahrs::protocol
