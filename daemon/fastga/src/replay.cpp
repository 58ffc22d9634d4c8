#include "ahrs/fastga/replay.hpp"

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/fastga/fastga.hpp"

namespace ahrs::fastga {

core::Status board_normalisation(const core::Dataset& data, const protocol::CalStart& start,
                                 core::Normalisation& out) {
  if (start.field_ut > 0.0f)
    return core::normalise_with_field(data, start.field_ut / data.mag_scale, out);
  return core::normalise_sphere_fit(data, out);
}

ReplayedRun replay_run(const core::Dataset& data, const protocol::CalStart& start,
                       std::optional<float> sin_inclination) {
  ReplayedRun r;
  r.settings = app::ga_settings_of(start);
  r.refine_iterations = app::refine_iterations_of(start);
  r.gene_mask = start.gene_mask == 0 ? core::kAllGenes : start.gene_mask;
  r.status = board_normalisation(data, start, r.norm);
  if (r.status != core::Status::ok) return r;
  r.gene_mask = app::resolve_gene_mask(r.settings, start.gene_mask, data, r.norm);
  r.status = run_ga(data, r.norm, r.settings, r.result);
  r.refine.genes = r.refine.start_genes = r.result.genes;
  if (r.refine_iterations > 0)
    r.status = core::refine_ga_result(data, r.settings, r.refine_iterations, r.status, r.result,
                                      r.refine);
  if (!sin_inclination || r.gene_mask != core::kYawGenes || r.status != core::Status::ok) return r;
  core::VerticalSettings vs;
  vs.sin_inclination = *sin_inclination;
  vs.accel_tolerance = r.settings.accel_tolerance;
  r.status = core::fit_vertical(data, r.result.norm, r.result.genes, vs, r.vertical);
  if (r.status != core::Status::ok) return r;
  r.status = core::vertical_result(data, r.settings, r.vertical, r.result);
  r.gene_mask = core::kYawVerticalGenes;
  return r;
}

}  // namespace ahrs::fastga
