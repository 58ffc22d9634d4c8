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

namespace {

struct ErrorCodeInfo {
  ErrorCode code;
  const char* name;  // the identifier: PROTOCOL.md's, and the daemon's JSON
  const char* text;
};

// Every error code once: its identifier and its text.
constexpr ErrorCodeInfo kErrorCodes[] = {
    {ErrorCode::ok, "ok", "ok"},
    {ErrorCode::unknown_message, "unknown_message", "unknown message"},
    {ErrorCode::bad_length, "bad_length", "bad payload length"},
    {ErrorCode::bad_value, "bad_value", "field value out of range"},
    {ErrorCode::busy, "busy", "board busy"},
    {ErrorCode::not_calibrated, "not_calibrated", "no active calibration"},
    {ErrorCode::storage_failure, "storage_failure", "non-volatile storage failure"},
    {ErrorCode::cancelled, "cancelled", "cancelled"},
    {ErrorCode::unsupported_version, "unsupported_version", "unsupported protocol version"},
    {ErrorCode::bad_session, "bad_session", "no session or wrong session id"},
    {ErrorCode::sequence_reused, "sequence_reused", "sequence number reused for another request"},
    {ErrorCode::not_running, "not_running", "no calibration running"},
    {ErrorCode::no_dataset, "no_dataset", "no such dataset"},
    {ErrorCode::collect_timeout, "collect_timeout", "dataset collection timed out"},
    {ErrorCode::fit_failed, "fit_failed", "fit failed"},
    {ErrorCode::field_radius, "field_radius", "corrected field radius out of range"},
    {ErrorCode::gain_range, "gain_range", "gain out of range"},
    {ErrorCode::off_diagonal, "off_diagonal", "off-diagonal term too large"},
    {ErrorCode::residual, "residual", "residual too large"},
    {ErrorCode::coverage, "coverage", "insufficient coverage"},
    {ErrorCode::dip_spread, "dip_spread", "dip spread too large"},
    {ErrorCode::mirror_solution, "mirror_solution", "mirror solution"},
    {ErrorCode::degenerate_solution, "degenerate_solution", "degenerate solution"},
};

constexpr const ErrorCodeInfo* find(ErrorCode e) {
  for (const ErrorCodeInfo& i : kErrorCodes)
    if (i.code == e) return &i;
  return nullptr;
}

constexpr bool every_valid_code_listed() {
  for (unsigned v = 0; v < 256; ++v) {
    const auto e = static_cast<ErrorCode>(v);
    if (is_valid(e) != (find(e) != nullptr)) return false;
  }
  return true;
}
static_assert(every_valid_code_listed(), "kErrorCodes lists exactly the valid codes");

}  // namespace

const char* error_code_text(ErrorCode e) {
  const ErrorCodeInfo* i = find(e);
  return i != nullptr ? i->text : "unknown error code";
}

const char* error_code_name(ErrorCode e) {
  const ErrorCodeInfo* i = find(e);
  return i != nullptr ? i->name : "unknown";
}

}  // namespace ahrs::protocol
