// The calibration dataset exactly as the board holds it: int16 sensor counts with their scales.
// The host replays a run from this same form, so both start from identical numbers.
#pragma once
#include <cstdint>

namespace ahrs::core {

// 4096 samples as in the paper's Table 1. 12 bytes each: 48 KB of static RAM on the board.
inline constexpr uint32_t kDatasetCapacity = 4096;

struct RawSample {
  int16_t mag[3];  // magnetometer counts, body axes x forward, y right, z down
  int16_t acc[3];  // accelerometer counts, same axes (zeros when the dataset has none)
};
static_assert(sizeof(RawSample) == 12, "RawSample is packed into 12 bytes on every target");

struct Dataset {
  RawSample samples[kDatasetCapacity];
  uint32_t count = 0;
  float mag_scale = 1.0f;  // input units per magnetometer count (µT on a board)
  float acc_scale = 0.0f;  // g per accelerometer count; 0 when the dataset has no accelerometer
};

}  // namespace ahrs::core
