// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): removes every 0x00 from a frame so
// that 0x00 can delimit frames on the serial line. Each block is a code byte c (1..255) followed
// by c - 1 non-zero bytes; c < 255 means "a zero follows" (except at the very end of the frame),
// c = 255 means 254 bytes with no zero. Overhead: 1 byte per 254, at least 1.
//
// These one-shot functions work on whole buffers (without the 0x00 delimiter). The serial
// decoder (frame.hpp) does the same decoding byte by byte.
#pragma once
#include <cstddef>
#include <cstdint>

#include "ahrs/protocol/status.hpp"

namespace ahrs::protocol {

// Largest possible COBS output for n input bytes (not counting the delimiter).
constexpr size_t cobs_max_encoded(size_t n) { return n + (n == 0 ? 1 : (n + 253) / 254); }

// Encodes n bytes into out. The encoding is canonical: no empty block is added after a final
// 254-byte run, so the same input always gives the same bytes (the examples in PROTOCOL.md).
// buffer_too_small when cap < the encoded size; out_len is then 0.
[[nodiscard]] Status cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap,
                                 size_t& out_len);

// Decodes n stuffed bytes (no delimiter). cobs_error when the input holds a 0x00 or a block runs
// past its end; buffer_too_small when the output does not fit. out_len is 0 on any error.
[[nodiscard]] Status cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap,
                                 size_t& out_len);

}  // namespace ahrs::protocol
