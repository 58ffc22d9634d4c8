#include "ahrs/protocol/status.hpp"

namespace ahrs::protocol {

const char* status_text(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::buffer_too_small: return "output buffer too small";
    case Status::payload_too_large: return "payload longer than 256 bytes";
    case Status::truncated: return "payload shorter than its fields";
    case Status::trailing_bytes: return "payload longer than its fields";
    case Status::bad_value: return "enum or bool value out of range";
    case Status::not_finite: return "float field is NaN or infinite";
    case Status::bad_string: return "string too long or containing NUL";
    case Status::bad_count: return "list count larger than its capacity";
    case Status::wrong_message: return "frame is not this message";
    case Status::unknown_message: return "no message with this type and kind";
    case Status::bad_kind: return "message not allowed with this kind";
    case Status::cobs_error: return "COBS block runs past the end of the frame";
    case Status::short_frame: return "frame too short or cut short";
    case Status::oversize: return "frame longer than 272 bytes";
    case Status::crc_mismatch: return "CRC mismatch";
    case Status::bad_version: return "unsupported protocol version";
    case Status::bad_header: return "undefined kind or reserved flags set";
  }
  return "unknown status";
}

}  // namespace ahrs::protocol
