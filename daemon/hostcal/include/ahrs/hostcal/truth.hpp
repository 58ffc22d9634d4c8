// The truth file: what a simulated dataset's sensor did and what a perfect calibration returns.
// One schema for the whole project (magcal simulate --truth, the emulator, the benchmarks):
//
//   {
//     "preset": "paper",            // or "custom"
//     "seed": 1, "samples": 4096,
//     "noise_sigma": 0.024,         // per axis, output units
//     "field": {"strength": 1, "unit": "unit"},
//     "distortion": {"K": [[3],[3],[3]], "bias": [3], "scale": 1},
//         // how the sensor distorts the unit field X̂: D = scale·(I + K)·X̂ + bias
//     "correction": {"K": [[3],[3],[3]], "bias": [3]},
//         // what a perfect fit returns in the output units: |D - K·D - bias| = 1 without noise,
//         // I - K = (I + K_d)⁻¹/scale, bias = (I + K_d)⁻¹·bias_d/scale
//     "correction_normalised": {"K": [[3],[3],[3]], "bias": [3]}
//         // the same for D/strength: I - K = (I + K_d)⁻¹, bias as in "correction"
//   }
//
// K matrices are row-major and lower-triangular. For the paper's preset (K_d = 0.2·I,
// bias_d = 0.5, scale 1) the correction is K = I/6, bias = 5/12·(1,1,1).
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/types.hpp"

namespace ahrs::hostcal {

struct Truth {
  std::string preset = "custom";
  uint64_t seed = 0;
  uint64_t samples = 0;
  double noise_sigma = 0.0;
  double field_strength = 1.0;
  std::string unit = "unit";
  Mat3d distortion_K{};
  Vec3d distortion_bias{};
  double distortion_scale = 1.0;
  Correction correction;             // output units
  Correction correction_normalised;  // output units divided by the field strength
};

// Fills the distortion, field strength and both corrections from D = scale·(I + K)·X̂ + bias;
// the other fields keep their defaults. Throws ahrs::Error (input) unless K is
// lower-triangular with 1 + K_ii > 0 and scale > 0.
Truth truth_from_distortion(const Mat3d& K, const Vec3d& bias, double scale);

// Fields in the order shown above.
nlohmann::ordered_json truth_to_json(const Truth& t);

// Throws ahrs::Error "source: field correction.K: expected ..." naming the first bad field.
Truth truth_from_json(const nlohmann::json& j, const std::string& source);

// Atomic write (temporary file and rename); throws ahrs::Error.
void write_truth(const std::string& path, const Truth& t);

// Throws ahrs::Error naming the file and the bad field, or the JSON syntax error.
Truth read_truth(const std::string& path);

}  // namespace ahrs::hostcal
