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

// The enum's own list, as a switch without a default: -Wswitch (an error in every build) names an
// enumerator left out here, and the static_assert below one left out of the table or of
// is_valid().
constexpr bool is_enumerator(ErrorCode e) {
  switch (e) {
    case ErrorCode::ok:
    case ErrorCode::unknown_message:
    case ErrorCode::bad_length:
    case ErrorCode::bad_value:
    case ErrorCode::busy:
    case ErrorCode::not_calibrated:
    case ErrorCode::storage_failure:
    case ErrorCode::cancelled:
    case ErrorCode::unsupported_version:
    case ErrorCode::bad_session:
    case ErrorCode::sequence_reused:
    case ErrorCode::not_running:
    case ErrorCode::no_dataset:
    case ErrorCode::collect_timeout:
    case ErrorCode::fit_failed:
    case ErrorCode::field_radius:
    case ErrorCode::gain_range:
    case ErrorCode::off_diagonal:
    case ErrorCode::residual:
    case ErrorCode::coverage:
    case ErrorCode::dip_spread:
    case ErrorCode::mirror_solution:
    case ErrorCode::degenerate_solution:
      return true;
  }
  return false;
}

constexpr bool table_is_the_enum() {
  for (unsigned v = 0; v < 256; ++v) {
    const auto e = static_cast<ErrorCode>(v);
    const bool listed = find(e) != nullptr;
    if (is_enumerator(e) != listed || is_valid(e) != listed) return false;
  }
  return true;
}
static_assert(table_is_the_enum(), "kErrorCodes lists every error code, and is_valid() agrees");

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
