// Wire-level enumerations shared by several messages, with the values PROTOCOL.md defines.
// Every enum is one byte on the wire. Each has an is_valid() found by argument-dependent lookup:
// the decoder rejects any other value as bad_value, so a received enum is always one of these.
#pragma once
#include <cstdint>

namespace ahrs::protocol {

// Header byte 2: what a frame is.
enum class Kind : uint8_t {
  request = 0,  // host to board; answered by exactly one reply with the same session and seq
  reply = 1,    // board to host, echoing the request's session and seq
  event = 2,    // board to host, unsolicited (streams, progress, logs); seq = event counter
};
constexpr bool is_valid(Kind k) { return static_cast<uint8_t>(k) <= 2; }

// Bit masks of the kinds a message may be sent as (Message::kKinds).
inline constexpr uint8_t kAsRequest = 1u << 0;
inline constexpr uint8_t kAsReply = 1u << 1;
inline constexpr uint8_t kAsEvent = 1u << 2;
constexpr uint8_t kind_bit(Kind k) { return static_cast<uint8_t>(1u << static_cast<uint8_t>(k)); }

// Header byte 1. Ranges (PROTOCOL.md "Message types"): 0x01-0x0f session and link, 0x10-0x1f
// streaming, 0x20-0x3f calibration and dataset, 0x40-0x6f reserved for future versions, 0x70-0x7f
// emulator and test only, 0x80-0xef reserved, 0xf0-0xfe vendor experiments; 0x00, 0xff never used.
// The named values are declared next to their messages (namespace msg_type in msg_*.hpp), so
// that a new message type touches only its group header and the registry.
enum class MsgType : uint8_t {};
// Any byte is a possible type on the wire, including 0x00 and 0xff, which no message uses: an
// unknown one is answered with a nack that names it in request_type, so MsgType fields accept
// every value.
constexpr bool is_valid(MsgType) { return true; }

// Error codes carried by nack (and by cal_result.status). 0x01-0x3f generic, 0x40-0x5f the
// calibration quality gates (one bit each in cal_result.quality_reasons: bit = code - 0x40).
enum class ErrorCode : uint8_t {
  ok = 0x00,
  unknown_message = 0x01,     // type (or type and kind) not implemented by this board
  bad_length = 0x02,          // payload shorter or longer than the message's fields
  bad_value = 0x03,           // a field outside its range; nack.offset says which
  busy = 0x04,                // the board cannot do this now (e.g. a calibration is running)
  not_calibrated = 0x05,      // needs an active calibration, and there is none
  storage_failure = 0x06,     // non-volatile write or verify failed
  cancelled = 0x07,           // the run was cancelled by cal_cancel
  unsupported_version = 0x08, // no common protocol version; detail = board min | max << 8
  bad_session = 0x09,         // no session open, or the request's session id is not the current
  sequence_reused = 0x0a,     // same session and seq as the last request, but different content
  not_running = 0x0b,         // cal_cancel with no calibration collecting or fitting
  no_dataset = 0x0c,          // no dataset, or dataset_id is not the current dataset's
  collect_timeout = 0x0d,     // collection did not reach its size or coverage in time
  fit_failed = 0x0e,          // the GA ended with a non-finite or invalid result
  field_radius = 0x40,        // quality gate: corrected field radius out of range
  gain_range = 0x41,          // quality gate: a diagonal gain out of range
  off_diagonal = 0x42,        // quality gate: an |off-diagonal| term too large
  residual = 0x43,            // quality gate: fitness residual (rms) above the limit
  coverage = 0x44,            // quality gate: field directions cover too little of the sphere
  dip_spread = 0x45,          // quality gate: spread of the gravity-field angle too large
  mirror_solution = 0x46,     // quality gate: a diagonal element of I - K not positive
  degenerate_solution = 0x47, // quality gate: I - K near singular or samples collapse
};
constexpr bool is_valid(ErrorCode e) {
  const uint8_t v = static_cast<uint8_t>(e);
  return v <= 0x0e || (v >= 0x40 && v <= 0x47);
}
inline constexpr uint8_t kFirstQualityCode = 0x40;
constexpr bool is_quality_gate(ErrorCode e) {
  return static_cast<uint8_t>(e) >= kFirstQualityCode && is_valid(e);
}
// Bit of cal_result.quality_reasons for a quality-gate code (0 for any other code).
constexpr uint32_t quality_bit(ErrorCode e) {
  return is_quality_gate(e) ? (1u << (static_cast<uint8_t>(e) - kFirstQualityCode)) : 0u;
}

enum class LogLevel : uint8_t { debug = 0, info = 1, warning = 2, error = 3 };
constexpr bool is_valid(LogLevel v) { return static_cast<uint8_t>(v) <= 3; }

// Calibration applied to the heading output.
enum class CalState : uint8_t {
  none = 0,    // no calibration: heading from raw field
  active = 1,  // a calibration is applied but not (yet) stored in a slot
  stored = 2,  // the applied calibration is the one in a valid slot
};
constexpr bool is_valid(CalState v) { return static_cast<uint8_t>(v) <= 2; }

enum class SlotState : uint8_t { empty = 0, valid = 1, corrupt = 2 };
constexpr bool is_valid(SlotState v) { return static_cast<uint8_t>(v) <= 2; }

enum class CalPhase : uint8_t {
  idle = 0,        // no run since boot
  collecting = 1,  // collecting the dataset from the live sensor
  fitting = 2,     // GA running
  done = 3,        // finished; cal_result.status says whether it passed the gates
  failed = 4,      // ended with an error (collect timeout, fit failure)
  cancelled = 5,   // cancelled by cal_cancel
};
constexpr bool is_valid(CalPhase v) { return static_cast<uint8_t>(v) <= 5; }

// on_device_ga: the GA alone (the paper's method); on_device_ga_lm: the GA, then a
// Levenberg-Marquardt refinement of its result on the board (cal_start.refine_iterations).
enum class CalMethod : uint8_t { on_device_ga = 0, on_device_ga_lm = 1 };
constexpr bool is_valid(CalMethod v) { return static_cast<uint8_t>(v) <= 1; }

// GA settings preset the host started from (recorded; the settings fields are authoritative).
enum class Preset : uint8_t { custom = 0, paper = 1 };
constexpr bool is_valid(Preset v) { return static_cast<uint8_t>(v) <= 1; }

// Same values as ahrs::core::Selection.
enum class Selection : uint8_t { roulette = 0, tournament = 1 };
constexpr bool is_valid(Selection v) { return static_cast<uint8_t>(v) <= 1; }

// Where the active calibration came from.
enum class CalSource : uint8_t { none = 0, on_device_ga = 1, host_upload = 2 };
constexpr bool is_valid(CalSource v) { return static_cast<uint8_t>(v) <= 2; }

// Estimator that produced a calibration (for records; the board applies all alike).
enum class FitMethod : uint8_t { unknown = 0, ga = 1, lm = 2, rls = 3 };
constexpr bool is_valid(FitMethod v) { return static_cast<uint8_t>(v) <= 3; }

enum class HeadingReference : uint8_t { magnetic = 0, true_north = 1 };
constexpr bool is_valid(HeadingReference v) { return static_cast<uint8_t>(v) <= 1; }

enum class TurntableMode : uint8_t { resume_manoeuvre = 0, hold = 1 };
constexpr bool is_valid(TurntableMode v) { return static_cast<uint8_t>(v) <= 1; }

// Codes of log events (log.code). 0x0000-0x00ff defined here, 0x8000-0xffff board specific.
namespace log_code {
inline constexpr uint16_t generic = 0x0000;
inline constexpr uint16_t boot = 0x0001;          // text: firmware version; sent after reset
inline constexpr uint16_t slot_corrupt = 0x0002;  // text names the slot; found at boot
inline constexpr uint16_t stream_overrun = 0x0003;// samples dropped: the link is too slow
inline constexpr uint16_t sensor_fault = 0x0004;  // a sensor read failed
inline constexpr uint16_t link_error = 0x0005;    // frames rejected by the board's decoder
}  // namespace log_code

// Info.capabilities bits.
namespace capability {
inline constexpr uint32_t gyro = 1u << 0;
inline constexpr uint32_t temperature = 1u << 1;
inline constexpr uint32_t turntable = 1u << 2;     // emulator: the turntable message works
inline constexpr uint32_t accel_term = 1u << 3;    // GA fitness accepts use_accelerometer
inline constexpr uint32_t sample_acceptance = 1u << 4;  // cal_start.min_angle_deg honoured
inline constexpr uint32_t vertical_fit = 1u << 5;  // cal_start_vertical works
}  // namespace capability

}  // namespace ahrs::protocol
