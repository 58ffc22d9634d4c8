// magcal's side of the core's quality gates (firmware/core quality.hpp): the limits magcal
// applies, the sentence a refused calibration prints, and the JSON of the figures, the model and
// the genes that were not calibrated.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "ahrs/core/quality.hpp"
#include "methods.hpp"

namespace ahrs::magcal {

// The board's limits, except the field radius: only with --radius-range (input units unknown).
core::GateLimits gate_limits(const FitOptions& o);

// "quality gate coverage: the samples cover too little ... (gene dx2 is not determined: ratio
// 1e+30, limit 8; 9 of 32 cells hit); also failed: residual". Empty when v.ok.
std::string gate_message(const core::GateVerdict& v, const core::GateLimits& limits);

// {"ok", "failed": [names], "field_radius", "rms", "dip_spread_deg", "dip_count",
//  "coverage": {"cells_hit", "share", "determination": {gene: ratio or "undetermined"}}}
nlohmann::json quality_json(const core::GateVerdict& v);

// Gene names of the mask ("dx0", ...), fitted or the rest.
nlohmann::json gene_names(uint16_t mask, bool fitted);

// "full" (all nine), "yaw" (core::kYawGenes) or the mask in hex.
std::string model_name(uint16_t mask);

// In a result JSON (hostcal::fit_result_json) replaces every value that depends on a gene
// outside the mask by null: its solution entry, and in input units row i of K and bias[i] when
// any gene of row i is fixed (the conversion mixes a row's genes with the normalisation).
void null_uncalibrated(nlohmann::ordered_json& result, uint16_t mask);

}  // namespace ahrs::magcal
