// Result codes of the protocol library itself (framing, CRC, field codecs). Every function that
// can fail returns one of these; objects that accumulate work (Writer, Reader) keep the FIRST
// error and ignore everything after it, as nanopb does, so a caller checks once at the end.
//
// These are local results. What travels on the wire in a nack is an ErrorCode (types.hpp);
// nack_code() maps a decode failure to the code the board answers with.
#pragma once
#include <cstdint>

namespace ahrs::protocol {

enum class Status : uint8_t {
  ok = 0,
  buffer_too_small = 1,   // the output buffer cannot hold the result
  payload_too_large = 2,  // a payload longer than kMaxPayload (256 bytes)
  truncated = 3,          // a payload ends before all of its fields
  trailing_bytes = 4,     // a payload is longer than its fields
  bad_value = 5,          // an enum or bool outside its defined values
  not_finite = 6,         // a float field is NaN or infinite (never allowed on the wire)
  bad_string = 7,         // a string longer than its limit or containing a NUL byte
  bad_count = 8,          // a list count larger than the list's capacity
  wrong_message = 9,      // decoding a frame into a struct of another type or kind
  unknown_message = 10,   // no message is registered for this type and kind
  bad_kind = 11,          // this message may not be sent with this kind
  cobs_error = 12,        // a COBS block runs past the end of its frame
  short_frame = 13,       // fewer bytes than a header and a CRC (16), or a block cut short
  oversize = 14,          // more than kMaxRawFrame bytes before the delimiter
  crc_mismatch = 15,      // the CRC-32C of the frame does not match
  bad_version = 16,       // a valid frame with a protocol version this library does not speak
  bad_header = 17,        // a valid frame with an undefined kind or non-zero reserved flags
};

// Short English text for a status, e.g. "CRC mismatch" (static storage, never null).
const char* status_text(Status s);

}  // namespace ahrs::protocol
