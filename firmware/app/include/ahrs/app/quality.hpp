// The quality gate: the one place where a calibration is checked before it becomes active (and
// so before it can ever be stored, since only the active calibration is stored). Every path
// that makes a calibration active goes through one of the two gate functions.
//
// Today the gate is the calibration core's check_solution (mirror and degenerate solutions) for
// on-device results, and the mirror/degenerate checks of the diagonal for host uploads, whose
// dataset the board does not have. The coverage, radius, gain, off-diagonal, residual and dip
// gates of issue 9 go here, each reporting its own protocol ErrorCode (0x40..) and its bit in
// quality_reasons; dip_stats() already gives the dip figures they need.
#pragma once
#include <cstdint>

#include "ahrs/app/calibration.hpp"
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::app {

struct GateVerdict {
  ahrs::protocol::ErrorCode status = ahrs::protocol::ErrorCode::ok;  // first failed gate, or ok
  uint32_t reasons = 0;  // quality_bit() of every gate that failed
  uint32_t detail = 0;   // for the first failure: nack.detail (e.g. the gene index)
};

// An on-device GA result, on the dataset it was fitted to.
GateVerdict gate_on_device(const ahrs::core::GaResult& r, const ahrs::core::Dataset& data);

// Parameters uploaded by the host (cal_set).
GateVerdict gate_upload(const CalibrationRecord& c);

// Dip (angle of the corrected field below the horizontal, asin(a·b / |a||b|), PROTOCOL.md
// section 10) over the dataset: mean and standard deviation in degrees. Zero when the dataset
// has no accelerometer data.
struct DipStats {
  float mean_deg = 0.0f;
  float spread_deg = 0.0f;
  uint32_t count = 0;  // samples with a usable accelerometer and field
};
DipStats dip_stats(const ahrs::core::Genes& g, const ahrs::core::Normalisation& n,
                   const ahrs::core::Dataset& data);

}  // namespace ahrs::app
