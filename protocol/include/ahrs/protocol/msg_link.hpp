// Session and link messages (types 0x01-0x0f): hello/info, ping, ack, nack, log.
// Field order here IS the wire order; units and ranges are in PROTOCOL.md.
#pragma once
#include <cstdint>

#include "ahrs/protocol/frame.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace msg_type {
inline constexpr MsgType hello{0x01};
inline constexpr MsgType ping{0x02};
inline constexpr MsgType ack{0x03};
inline constexpr MsgType nack{0x04};
inline constexpr MsgType log{0x05};
}  // namespace msg_type

inline constexpr uint8_t kSlotCount = 2;
inline constexpr size_t kSerialMax = 24;   // characters of a board serial number
inline constexpr size_t kModelMax = 24;    // characters of a sensor model name
inline constexpr size_t kLogTextMax = 64;  // characters of a log text

// Request opening a session. The header carries the new session id (random, non-zero); the
// payload the range of protocol versions the host speaks.
struct Hello {
  static constexpr const char* kName = "hello";
  static constexpr MsgType kType = msg_type::hello;
  static constexpr uint8_t kKinds = kAsRequest;
  uint8_t min_version = kProtocolVersion;
  uint8_t max_version = kProtocolVersion;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.min_version, "min_version");
    v(m.max_version, "max_version");
  }
};

// One non-volatile calibration slot as the board found it.
struct SlotInfo {
  static constexpr const char* kName = "slot";
  SlotState state = SlotState::empty;
  uint32_t sequence = 0;  // store counter of the slot's content; the higher valid one is newer
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.state, "state");
    v(m.sequence, "sequence");
  }
};

// Reply to hello: what the board is.
struct Info {
  static constexpr const char* kName = "info";
  static constexpr MsgType kType = msg_type::hello;
  static constexpr uint8_t kKinds = kAsReply;
  uint8_t protocol_version = kProtocolVersion;  // the version used from now on in this session
  uint8_t firmware_major = 0;
  uint8_t firmware_minor = 0;
  uint8_t firmware_patch = 0;
  uint32_t boot_id = 0;       // random at each reset: a change means the board rebooted
  uint32_t capabilities = 0;  // capability:: bits
  float mag_scale = 0;        // µT per magnetometer count
  float acc_scale = 0;        // g per accelerometer count
  float gyro_scale = 0;       // °/s per gyro count
  float mag_full_scale = 0;   // ± µT
  float acc_full_scale = 0;   // ± g
  float gyro_full_scale = 0;  // ± °/s
  uint16_t sample_rate_hz = 0;
  uint16_t max_sample_rate_hz = 0;
  uint16_t dataset_capacity = 0;  // samples the board can hold for a calibration
  CalState cal_state = CalState::none;
  SlotInfo slots[kSlotCount] = {};
  char serial[kSerialMax + 1] = {};
  char sensor_model[kModelMax + 1] = {};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.protocol_version, "protocol_version");
    v(m.firmware_major, "firmware_major");
    v(m.firmware_minor, "firmware_minor");
    v(m.firmware_patch, "firmware_patch");
    v(m.boot_id, "boot_id");
    v(m.capabilities, "capabilities");
    v(m.mag_scale, "mag_scale");
    v(m.acc_scale, "acc_scale");
    v(m.gyro_scale, "gyro_scale");
    v(m.mag_full_scale, "mag_full_scale");
    v(m.acc_full_scale, "acc_full_scale");
    v(m.gyro_full_scale, "gyro_full_scale");
    v(m.sample_rate_hz, "sample_rate_hz");
    v(m.max_sample_rate_hz, "max_sample_rate_hz");
    v(m.dataset_capacity, "dataset_capacity");
    v(m.cal_state, "cal_state");
    v(m.slots, "slots");
    v(m.serial, "serial");
    v(m.sensor_model, "sensor_model");
  }
};

struct Ping {
  static constexpr const char* kName = "ping";
  static constexpr MsgType kType = msg_type::ping;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

struct PingReply {
  static constexpr const char* kName = "ping_reply";
  static constexpr MsgType kType = msg_type::ping;
  static constexpr uint8_t kKinds = kAsReply;
  uint64_t device_time_us = 0;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.device_time_us, "device_time_us");
  }
};

// Success of a request that returns no data. `value` is defined per request (PROTOCOL.md).
struct Ack {
  static constexpr const char* kName = "ack";
  static constexpr MsgType kType = msg_type::ack;
  static constexpr uint8_t kKinds = kAsReply;
  MsgType request_type = msg_type::ping;
  uint32_t value = 0;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.request_type, "request_type");
    v(m.value, "value");
  }
};

// Refusal of a request: nothing was executed (except for the codes documented otherwise).
struct Nack {
  static constexpr const char* kName = "nack";
  static constexpr MsgType kType = msg_type::nack;
  static constexpr uint8_t kKinds = kAsReply;
  MsgType request_type = msg_type::ping;
  ErrorCode code = ErrorCode::ok;
  uint16_t offset = 0xffff;  // byte offset in the request payload of the bad field, or 0xffff
  uint32_t detail = 0;       // code-specific detail (PROTOCOL.md "Error codes")
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.request_type, "request_type");
    v(m.code, "code");
    v(m.offset, "offset");
    v(m.detail, "detail");
  }
};

struct Log {
  static constexpr const char* kName = "log";
  static constexpr MsgType kType = msg_type::log;
  static constexpr uint8_t kKinds = kAsEvent;
  LogLevel level = LogLevel::info;
  uint16_t code = 0;  // log_code::
  char text[kLogTextMax + 1] = {};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.level, "level");
    v(m.code, "code");
    v(m.text, "text");
  }
};

}  // namespace ahrs::protocol
