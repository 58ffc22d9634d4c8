// Streaming messages (types 0x10-0x1f): sample rate, raw samples, heading.
// Axes: body x forward, y right, z down (NED). Field order here IS the wire order.
#pragma once
#include <cstdint>

#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace msg_type {
inline constexpr MsgType set_sample_rate{0x10};
inline constexpr MsgType raw_stream{0x11};
inline constexpr MsgType raw_sample{0x12};
inline constexpr MsgType heading_stream{0x13};
inline constexpr MsgType heading_sample{0x14};
}  // namespace msg_type

// Sets the sensor sample rate (1 .. Info.max_sample_rate_hz). Ack value = the rate applied.
struct SetSampleRate {
  static constexpr const char* kName = "set_sample_rate";
  static constexpr MsgType kType = msg_type::set_sample_rate;
  static constexpr uint8_t kKinds = kAsRequest;
  uint16_t rate_hz = 100;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.rate_hz, "rate_hz");
  }
};

// Starts (enable) or stops raw_sample events; one event per `divider` sensor samples.
struct RawStream {
  static constexpr const char* kName = "raw_stream";
  static constexpr MsgType kType = msg_type::raw_stream;
  static constexpr uint8_t kKinds = kAsRequest;
  bool enable = false;
  uint16_t divider = 1;  // >= 1
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.enable, "enable");
    v(m.divider, "divider");
  }
};

// One sensor sample in counts, with the scales that turn them into units.
struct RawSample {
  static constexpr const char* kName = "raw_sample";
  static constexpr MsgType kType = msg_type::raw_sample;
  static constexpr uint8_t kKinds = kAsEvent;
  uint64_t device_time_us = 0;
  uint32_t sequence = 0;  // +1 per sensor sample (not per event): gaps show lost samples
  int16_t mag[3] = {};    // counts; × mag_scale = µT
  int16_t acc[3] = {};    // counts; × acc_scale = g, along gravity: (0, 0, +1 g) when level
  int16_t gyro[3] = {};   // counts; × gyro_scale = °/s
  int16_t temperature_centi = 0;  // °C × 100
  float mag_scale = 0;   // µT per count
  float acc_scale = 0;   // g per count
  float gyro_scale = 0;  // °/s per count
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.device_time_us, "device_time_us");
    v(m.sequence, "sequence");
    v(m.mag, "mag");
    v(m.acc, "acc");
    v(m.gyro, "gyro");
    v(m.temperature_centi, "temperature_centi");
    v(m.mag_scale, "mag_scale");
    v(m.acc_scale, "acc_scale");
    v(m.gyro_scale, "gyro_scale");
  }
};

// Starts or stops heading_sample events. With reference = true_north the board adds
// declination_deg (east positive) to the magnetic heading.
struct HeadingStream {
  static constexpr const char* kName = "heading_stream";
  static constexpr MsgType kType = msg_type::heading_stream;
  static constexpr uint8_t kKinds = kAsRequest;
  bool enable = false;
  uint16_t divider = 1;  // >= 1
  HeadingReference reference = HeadingReference::magnetic;
  float declination_deg = 0;  // [-180, 180]
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.enable, "enable");
    v(m.divider, "divider");
    v(m.reference, "reference");
    v(m.declination_deg, "declination_deg");
  }
};

// Tilt-compensated heading (formula in PROTOCOL.md "Conventions").
struct HeadingSample {
  static constexpr const char* kName = "heading_sample";
  static constexpr MsgType kType = msg_type::heading_sample;
  static constexpr uint8_t kKinds = kAsEvent;
  uint64_t device_time_us = 0;
  uint32_t sequence = 0;    // sensor sample sequence, as in raw_sample
  float heading_deg = 0;    // [0, 360)
  float pitch_deg = 0;      // [-90, 90], nose up positive
  float roll_deg = 0;       // (-180, 180], right wing down positive
  float gyro_rate_dps = 0;  // |angular rate| in °/s, for "is the board still"
  bool calibrated = false;  // a calibration was applied to the field
  HeadingReference reference = HeadingReference::magnetic;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.device_time_us, "device_time_us");
    v(m.sequence, "sequence");
    v(m.heading_deg, "heading_deg");
    v(m.pitch_deg, "pitch_deg");
    v(m.roll_deg, "roll_deg");
    v(m.gyro_rate_dps, "gyro_rate_dps");
    v(m.calibrated, "calibrated");
    v(m.reference, "reference");
  }
};

}  // namespace ahrs::protocol
