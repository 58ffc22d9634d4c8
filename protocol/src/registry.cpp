#include "ahrs/protocol/registry.hpp"

namespace ahrs::protocol {

const char* message_name(MsgType type, Kind kind) {
  const char* name = "unknown";
  FrameHeader h;
  h.type = type;
  h.kind = kind;
  for_each_message([&]<class M>(M*) {
    if (frame_is<M>(h)) name = M::kName;
  });
  return name;
}

const char* error_code_text(ErrorCode e) {
  switch (e) {
    case ErrorCode::ok: return "ok";
    case ErrorCode::unknown_message: return "unknown message";
    case ErrorCode::bad_length: return "bad payload length";
    case ErrorCode::bad_value: return "field value out of range";
    case ErrorCode::busy: return "board busy";
    case ErrorCode::not_calibrated: return "no active calibration";
    case ErrorCode::storage_failure: return "non-volatile storage failure";
    case ErrorCode::cancelled: return "cancelled";
    case ErrorCode::unsupported_version: return "unsupported protocol version";
    case ErrorCode::bad_session: return "no session or wrong session id";
    case ErrorCode::sequence_reused: return "sequence number reused for another request";
    case ErrorCode::not_running: return "no calibration running";
    case ErrorCode::no_dataset: return "no such dataset";
    case ErrorCode::collect_timeout: return "dataset collection timed out";
    case ErrorCode::fit_failed: return "fit failed";
    case ErrorCode::field_radius: return "corrected field radius out of range";
    case ErrorCode::gain_range: return "gain out of range";
    case ErrorCode::off_diagonal: return "off-diagonal term too large";
    case ErrorCode::residual: return "residual too large";
    case ErrorCode::coverage: return "insufficient coverage";
    case ErrorCode::dip_spread: return "dip spread too large";
    case ErrorCode::mirror_solution: return "mirror solution";
    case ErrorCode::degenerate_solution: return "degenerate solution";
  }
  return "unknown error code";
}

}  // namespace ahrs::protocol
