// The paper's simulated magnetometer data (section 5) from ahrs_sim's paper preset:
//   u uniform in (-π/2, π/2), v uniform in (-π, π), X̂ = (cos u cos v, sin u, cos u sin v),
//   X = X̂ + K·X̂ + ΔX + δ,  K = 0.2·I,  ΔX = 0.5·(1,1,1),  δ ~ N(0, 0.024²) per axis,
// quantised into the board's Dataset as counts = round(X / unit). The truth every method is
// compared with is the correction that undoes the distortion, from hostcal's truth_from_distortion
// (K = I/6, ΔX = 5/12·(1,1,1) for the preset).
#pragma once
#include <cstdint>
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/hostcal/correction.hpp"

namespace ahrs::bench {

// Field units per count. |X| <= 1.2 + 0.5 + noise < 1.9, far inside int16 at this resolution,
// and 1e-4 is 0.4% of the noise σ, so quantisation adds nothing measurable.
inline constexpr double kPaperUnit = 1e-4;

// Fills data with the preset's 4096 samples for `seed`; on failure returns false and says why.
bool paper_dataset(uint64_t seed, double unit, core::Dataset& data, std::string& error);

// The preset's exact correction in field units (the truth of Table 2).
hostcal::Correction paper_truth();

}  // namespace ahrs::bench
