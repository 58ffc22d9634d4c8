// The host's quality gate: checked before the host uploads a calibration (cal_set), so nothing
// the host fitted can become active, or be stored, without passing it. It is the calibration
// core's gates (ahrs/core/quality.hpp) with the board's limits (ahrs/app/run_settings.hpp): the
// very code and numbers the board applies to its own results, and again on upload.
#pragma once
#include <cstdint>
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::ahrsd {

struct GateResult {
  ahrs::protocol::ErrorCode code = ahrs::protocol::ErrorCode::ok;  // first failed gate
  uint32_t reasons = 0;  // quality_bit of every failed gate
  uint32_t detail = 0;   // for the first failure: the gene, when one applies
  std::string reason;    // plain sentences, the first failure first; empty when all passed
  core::QualityFigures figures{};
  bool ok() const { return code == ahrs::protocol::ErrorCode::ok; }
};

// A host calibration of the genes of gene_mask on the dataset it was fitted to; dip_weight > 0
// when the fit used the accelerometer term (its rows then count for coverage).
GateResult check_host_calibration(const core::Genes& genes, const core::Normalisation& norm,
                                  const core::Dataset& data,
                                  uint16_t gene_mask = core::kAllGenes,
                                  float dip_weight = 0.0f);

// A plain sentence for a gate failure reported by the board (nack or cal_result status).
std::string gate_sentence(ahrs::protocol::ErrorCode code);

// The same with the nack's detail (the gene a gain, off-diagonal, mirror, degenerate or
// coverage failure names).
std::string gate_sentence(ahrs::protocol::ErrorCode code, uint32_t detail);

// Every failed gate of a quality_reasons mask, one sentence each, joined by "; ".
std::string reasons_sentence(uint32_t reasons);

}  // namespace ahrs::ahrsd
