// A board's on-device run done again on the host from its dataset, with the board's own code:
// the normalisation the board computes (the sphere fit, or cal_start's field_ut), the settings as
// the board maps cal_start (firmware/app run_settings.hpp, a gene mask of 0 resolved on the
// dataset), the GA (run_ga, bit-identical to the board's), the board's refinement when the run's
// method has one, and for a cal_start_vertical run on the reduced model the board's vertical fit
// and its rescaling. The project's one replay: ahrsd's verify, ahrs-onboard-bench and the tests
// compare a board's result with it.
#pragma once
#include <cstdint>
#include <optional>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/protocol/msg_calibration.hpp"

namespace ahrs::fastga {

struct ReplayedRun {
  // The first step that failed, else the result's verdict as the board's finish() reports it
  // (ok, mirror_solution or degenerate_solution: a result the board's gates then refuse).
  core::Status status = core::Status::ok;
  core::Normalisation norm{};       // the run's (result.norm is the vertical fit's rescaled one)
  core::GaSettings settings{};      // the GA's, gene mask resolved
  core::GaResult result{};          // what the board reports
  core::RefineResult refine{};      // start_genes: the GA's genes, with a refinement or without
  core::VerticalResult vertical{};  // no pass without the vertical fit
  uint32_t refine_iterations = 0;   // the method's trials at most; 0: the GA alone
  uint16_t gene_mask = 0;           // the genes the result fits
  // The vertical fit ran to its end (its result may still be a mirror or degenerate one).
  [[nodiscard]] bool vertical_fitted() const { return gene_mask == core::kYawVerticalGenes; }
};

// The normalisation exactly as the board computes it for this run: the sphere fit, or the field
// strength field_ut / mag_scale (in float, as on the board).
[[nodiscard]] core::Status board_normalisation(const core::Dataset& data,
                                               const protocol::CalStart& start,
                                               core::Normalisation& out);

// The run of `start` (sin_inclination: the run's cal_start_vertical; nullopt for cal_start).
ReplayedRun replay_run(const core::Dataset& data, const protocol::CalStart& start,
                       std::optional<float> sin_inclination = std::nullopt);

}  // namespace ahrs::fastga
