#include "ahrs/protocol/cobs.hpp"

namespace ahrs::protocol {

Status cobs_encode(const uint8_t* in, size_t n, uint8_t* out, size_t cap, size_t& out_len) {
  out_len = 0;
  if (cap < 1) return Status::buffer_too_small;
  size_t code_at = 0;  // where the current block's code byte goes
  size_t o = 1;
  uint8_t code = 1;    // 1 + data bytes in the current block
  for (size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      if (o >= cap) return Status::buffer_too_small;
      code_at = o++;
      code = 1;
      continue;
    }
    if (o >= cap) return Status::buffer_too_small;
    out[o++] = in[i];
    ++code;
    // A full block (254 data bytes) carries no implied zero. Start the next block only if more
    // input follows: this keeps the encoding canonical (no empty block at the end).
    if (code == 0xff && i + 1 < n) {
      out[code_at] = code;
      if (o >= cap) return Status::buffer_too_small;
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  out_len = o;
  return Status::ok;
}

Status cobs_decode(const uint8_t* in, size_t n, uint8_t* out, size_t cap, size_t& out_len) {
  out_len = 0;
  size_t i = 0;
  size_t o = 0;
  while (i < n) {
    const uint8_t code = in[i++];
    if (code == 0) return Status::cobs_error;
    const size_t data = code - 1u;
    if (n - i < data) return Status::cobs_error;
    for (size_t k = 0; k < data; ++k) {
      if (in[i] == 0) return Status::cobs_error;
      if (o >= cap) return Status::buffer_too_small;
      out[o++] = in[i++];
    }
    // A block shorter than 254 implies a zero, unless it is the last block of the frame.
    if (code != 0xff && i < n) {
      if (o >= cap) return Status::buffer_too_small;
      out[o++] = 0;
    }
  }
  out_len = o;
  return Status::ok;
}

}  // namespace ahrs::protocol
