// The paper's simulated magnetometer data (section 5) quantised into the board's Dataset:
//   u uniform in (-π/2, π/2), v uniform in (-π, π), X̂ = (cos u cos v, sin u, cos u sin v),
//   X = X̂ + K·X̂ + ΔX + δ,  K = 0.2·I,  ΔX = 0.5·(1,1,1),  δ ~ N(0, 0.024²) per axis,
// then counts = round(X / unit). The correction that undoes it is K = I/6, ΔX = 5/12·(1,1,1)
// (X̂ = X/1.2 - 0.5/1.2), the truth every method is compared with.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"

namespace ahrs::bench {

inline constexpr double kPaperUnit = 1e-4;  // field units per count: |X| <= 1.9 fits int16
inline constexpr double kTruthGain = 1.0 / 6.0;
inline constexpr double kTruthBias = 5.0 / 12.0;

// Fills data with `count` samples (<= the dataset's capacity) drawn with Pcg32 seeded by `seed`.
// Returns false if a value would not fit an int16 count (it cannot for the paper's settings).
bool paper_dataset(uint64_t seed, uint32_t count, double unit, core::Dataset& data);

}  // namespace ahrs::bench
