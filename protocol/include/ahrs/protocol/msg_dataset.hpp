// Dataset messages (types 0x28-0x29): the exact int16 samples a run used, so the host can
// replay it bit for bit. Field order here IS the wire order.
#pragma once
#include <cstdint>

#include "ahrs/protocol/msg_calibration.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::protocol {

namespace msg_type {
inline constexpr MsgType dataset_info{0x28};
inline constexpr MsgType dataset_read{0x29};
}  // namespace msg_type

// A dataset_chunk of 20 samples is 249 payload bytes, the most that fits in 256.
inline constexpr uint8_t kMaxChunkSamples = 20;

// One dataset sample: 12 bytes on the wire, the same bytes the dataset CRC covers.
struct DatasetSample {
  static constexpr const char* kName = "sample";
  int16_t mag[3] = {};  // counts, × DatasetInfo.mag_scale = µT
  int16_t acc[3] = {};  // counts, × DatasetInfo.acc_scale = g (zeros without accelerometer)
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.mag, "mag");
    v(m.acc, "acc");
  }
};

struct DatasetInfoGet {
  static constexpr const char* kName = "dataset_info_get";
  static constexpr MsgType kType = msg_type::dataset_info;
  static constexpr uint8_t kKinds = kAsRequest;
  template <class V, class M>
  static constexpr void fields(V&, M&) {}
};

// The last run's dataset and the settings it was collected and fitted with. nack no_dataset
// before any run. While collecting, count grows and crc covers the samples so far.
struct DatasetInfo {
  static constexpr const char* kName = "dataset_info";
  static constexpr MsgType kType = msg_type::dataset_info;
  static constexpr uint8_t kKinds = kAsReply;
  uint32_t dataset_id = 0;
  uint16_t count = 0;
  uint16_t capacity = 0;
  float mag_scale = 0;  // µT per count
  float acc_scale = 0;  // g per count; 0 when the dataset has no accelerometer
  uint32_t crc = 0;     // CRC-32C of the count 12-byte samples in order
  CalStart settings{};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.dataset_id, "dataset_id");
    v(m.count, "count");
    v(m.capacity, "capacity");
    v(m.mag_scale, "mag_scale");
    v(m.acc_scale, "acc_scale");
    v(m.crc, "crc");
    v(m.settings, "settings");
  }
};

// Reads samples [offset, offset + count) of dataset dataset_id. count 1..20. nack no_dataset
// (detail = the current dataset_id) or bad_value (range past the end).
struct DatasetRead {
  static constexpr const char* kName = "dataset_read";
  static constexpr MsgType kType = msg_type::dataset_read;
  static constexpr uint8_t kKinds = kAsRequest;
  uint32_t dataset_id = 0;
  uint32_t offset = 0;
  uint8_t count = kMaxChunkSamples;
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.dataset_id, "dataset_id");
    v(m.offset, "offset");
    v(m.count, "count");
  }
};

struct DatasetChunk {
  static constexpr const char* kName = "dataset_chunk";
  static constexpr MsgType kType = msg_type::dataset_read;
  static constexpr uint8_t kKinds = kAsReply;
  uint32_t dataset_id = 0;
  uint32_t offset = 0;
  uint8_t count = 0;
  DatasetSample samples[kMaxChunkSamples] = {};
  template <class V, class M>
  static constexpr void fields(V& v, M& m) {
    v(m.dataset_id, "dataset_id");
    v(m.offset, "offset");
    v(m.count, "count");
    v.list(m.samples, m.count, "samples");
  }
};

}  // namespace ahrs::protocol
