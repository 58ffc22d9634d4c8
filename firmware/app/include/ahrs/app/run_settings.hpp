// cal_start → the GA settings of a run: the one mapping that the board, the host replay (ahrsd
// verify), bench/onboard and the end-to-end tests all call, so a replay runs exactly what the
// board ran, the accelerometer term and a reduced model included.
//
// gene_mask 0 in cal_start means "the model the coverage determines": resolved only once the
// dataset is complete and normalised (core::choose_gene_mask with the board's gate limits),
// in the same way on the board and on the host.
#pragma once
#include <cstdint>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/protocol/msg_calibration.hpp"

namespace ahrs::app {

// The limits the board's quality gates apply (the core's defaults); the host checks its own
// calibrations against the same ones.
const ahrs::core::GateLimits& board_gate_limits();

// The run's settings; a gene_mask of 0 is left at all nine genes until resolved (below).
// use_accelerometer sets the dip weight to accel_weight (else 0: the paper's fitness).
ahrs::core::GaSettings ga_settings_of(const ahrs::protocol::CalStart& m);

// The same, with gene_mask 0 resolved on the run's dataset and normalisation.
ahrs::core::GaSettings ga_settings_of(const ahrs::protocol::CalStart& m,
                                      const ahrs::core::Dataset& data,
                                      const ahrs::core::Normalisation& norm);

// The refinement trials of a run: cal_start.refine_iterations for on_device_ga_lm, 0 (the GA
// alone) for on_device_ga.
uint32_t refine_iterations_of(const ahrs::protocol::CalStart& m);

// The first field of a cal_start whose method settings the board cannot run, or nullptr:
// on_device_ga_lm needs 1..kMaxRefineIterations refinement trials, on_device_ga none.
const void* bad_method_field(const ahrs::protocol::CalStart& m);

// The gene mask a run fits: `requested` (cal_start's), or for 0 the one the coverage of the
// dataset determines (with the settings' accelerometer term). Sets it in s and returns it.
uint16_t resolve_gene_mask(ahrs::core::GaSettings& s, uint16_t requested,
                           const ahrs::core::Dataset& data, const ahrs::core::Normalisation& norm);

}  // namespace ahrs::app
