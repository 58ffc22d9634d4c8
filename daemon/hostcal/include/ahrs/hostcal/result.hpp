// The JSON object a calibration prints (magcal fit) or stores (the daemon). Fields:
//   method        "ga", ...
//   status        "ok" (a failed calibration is an error, never a result)
//   solution      the 9 genes in normalised units, paper order {Δx0, Δx1, Δx2, k00, k10, k11,
//                 k20, k21, k22}
//   normalisation {centre [3], scale} in input units, plus centre_counts, scale_counts,
//                 unit_per_count (input units per count) and source ("sphere_fit" or "field")
//   bias [3], K [[3],[3],[3]]   the correction in input units, zeros above the diagonal:
//                 corrected = D - K·D - bias, |corrected| ≈ 1 for the samples as given
//   fitness       {sse, rms, mean_abs} over the whole dataset, normalised units (fitness.hpp)
//   samples       samples calibrated on (after subsampling); input_samples: rows read
//   generations, seed, elapsed_ms (the method's own run time)
// Method-specific fields are added beside these; they never replace one.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/status.hpp"
#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/types.hpp"

namespace ahrs::hostcal {

struct FitReport {
  std::string method;
  GeneVector genes{};
  core::Normalisation norm{};
  bool field_given = false;  // normalisation scale from --field rather than the sphere fit
  double unit = 1.0;         // input units per count
  core::FitnessSummary fitness{};
  uint32_t samples = 0;
  std::size_t input_samples = 0;
  uint32_t generations = 0;
  uint64_t seed = 0;
  double elapsed_ms = 0.0;
  nlohmann::json extra = nlohmann::json::object();
};

// Fields in the order listed above, then the extra ones. Throws std::logic_error when an extra
// field would replace a standard one.
nlohmann::ordered_json fit_result_json(const FitReport& r);

}  // namespace ahrs::hostcal
