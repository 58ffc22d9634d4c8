// The quality gate: the one place where a calibration is checked before it becomes active (and
// so before it can ever be stored, since only the active calibration is stored). Every path
// that makes a calibration active goes through one of the two gate functions.
//
// Both call the calibration core's gates (ahrs/core/quality.hpp, the very code ahrsd and magcal
// check host calibrations with) with the board's limits (run_settings.hpp): on-device results on
// their dataset (all eight gates), host uploads without one (mirror, degenerate, gain range,
// off-diagonal). Each failure is its own protocol ErrorCode (0x40 + gate) and quality bit.
#pragma once
#include <cstdint>

#include "ahrs/app/calibration.hpp"
#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/protocol/types.hpp"

namespace ahrs::app {

struct GateVerdict {
  ahrs::protocol::ErrorCode status = ahrs::protocol::ErrorCode::ok;  // first failed gate, or ok
  uint32_t reasons = 0;  // quality_bit() of every gate that failed
  uint32_t detail = 0;   // for the first failure: nack.detail (e.g. the gene index)
  ahrs::core::QualityFigures figures{};  // coverage, radius, rms, dip spread as judged
};

// The protocol code of a core gate: 0x40 + its index (PROTOCOL.md section 13).
constexpr ahrs::protocol::ErrorCode gate_code(ahrs::core::Gate g) {
  return static_cast<ahrs::protocol::ErrorCode>(ahrs::protocol::kFirstQualityCode +
                                                static_cast<uint8_t>(g));
}
// And back: the core gate of a quality-gate code (protocol::is_quality_gate).
constexpr ahrs::core::Gate gate_of(ahrs::protocol::ErrorCode c) {
  return static_cast<ahrs::core::Gate>(static_cast<uint8_t>(c) - ahrs::protocol::kFirstQualityCode);
}

// An on-device GA result that fitted the genes of `gene_mask` with settings s (its accelerometer
// term), on the dataset it was fitted to. fit_failed when a gene is not finite.
GateVerdict gate_on_device(const ahrs::core::GaResult& r, const ahrs::core::Dataset& data,
                           const ahrs::core::GaSettings& s, uint16_t gene_mask);

// A yaw-only run with the vertical axis fitted from the dip (cal_start_vertical): the reduced
// model's gates on `horizontal`, the result before the vertical fit (the coverage and the
// determination of what level data determine, the magnitude's residual, the field radius), then
// the whole correction `r`: its genes' validity, gains, off-diagonal terms, and its dip spread. The vertical
// genes' own evidence is the dip at the inclination the host sent, which the determination's
// matrix does not model.
GateVerdict gate_vertical(const ahrs::core::GaResult& horizontal, const ahrs::core::GaResult& r,
                          const ahrs::core::Dataset& data, const ahrs::core::GaSettings& s);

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
