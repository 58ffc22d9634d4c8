// The host's quality gate: checked before the host uploads a calibration (cal_set), so nothing
// the host fitted can become active, or be stored, without passing it. The board checks its own
// gate again on upload (firmware/app/quality.hpp).
//
// Today: the calibration core's mirror and degenerate-solution checks, on the dataset the fit
// used (the very check the board applies to its on-device results). The coverage, radius, gain,
// off-diagonal, residual and dip gates of issue 9 are added here, each with its protocol code.
#pragma once
#include <string>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::ahrsd {

struct GateResult {
  ahrs::protocol::ErrorCode code = ahrs::protocol::ErrorCode::ok;  // first failed gate
  std::string reason;  // a plain sentence, empty when every gate passed
  bool ok() const { return code == ahrs::protocol::ErrorCode::ok; }
};

GateResult check_host_calibration(const core::Genes& genes, const core::Normalisation& norm,
                                  const core::Dataset& data);

// A plain sentence for a gate failure reported by the board (nack or cal_result status).
std::string gate_sentence(ahrs::protocol::ErrorCode code);

}  // namespace ahrs::ahrsd
