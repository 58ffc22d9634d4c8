// One limited-rotation scenario (a vehicle that cannot tumble): the vehicle simulator's samples (firmware/sim
// vehicle_sim.hpp) taken through the same path as `magcal fit` (hostcal: int16 quantisation,
// the core's sphere-fit normalisation, gravity directions as the core computes them), and the
// heading error of a calibration against the truth.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/sim/vehicle_sim.hpp"

namespace ahrs::bench {

// How far from 1 g an accelerometer reading may be for its sample to enter the dip term (as the
// core's GaSettings::accel_tolerance default).
inline constexpr float kAccelTolerance = 0.1f;

struct Scenario {
  sim::VehicleSettings settings{};
  hostcal::Recording recording;
  std::unique_ptr<core::Dataset> data = std::make_unique<core::Dataset>();
  hostcal::DatasetInfo info;
  core::Normalisation norm{};
  std::vector<est::Vec3d> normalised;  // (counts - centre)/scale
  std::vector<est::Vec3d> gravity;     // unit, or zero where the sample has none
};

// Simulates and prepares; throws ahrs::Error when the normalisation fails.
Scenario make_scenario(const sim::VehicleSettings& s);

// The exact correction of the scenario's distortion in its normalised units (paper order): the
// genes that map every noise-free reading to the unit field direction. The vehicle's
// D = S·(I + K)·X̂ + bias is normalised to n = α·(I + K)·X̂ + β (α = S/(unit·scale),
// β = (bias/unit - centre)/scale), so A = I - K_genes = (I + K)⁻¹/α and ΔX = A·β; both lower
// triangular like the model.
est::Genes9 true_genes(const Scenario& sc);

struct HeadingError {
  double rms_deg = 0;
  double max_deg = 0;
  double level_rms_deg = 0;  // the level attitudes alone: no vertical error enters there
};

// Tilt-compensated heading (true pitch and roll, PROTOCOL.md section 10) of the noise-free
// readings corrected by the genes (normalised units, paper order), against the true heading:
// headings every 5°, pitch and roll each at -e, -e/2, 0, e/2, e with e = min(envelope, 60°)
// (beyond 60° the heading itself is ill-conditioned); level only when `level_only`.
HeadingError heading_error(const Scenario& sc, const est::Genes9& genes, bool level_only);

// The same grid with e = tilt_deg whatever the scenario's envelope: a yaw-only calibration
// scored at the small tilts a hull really has (an independent set of attitudes).
HeadingError heading_error_at_tilt(const Scenario& sc, const est::Genes9& genes, double tilt_deg);

}  // namespace ahrs::bench
