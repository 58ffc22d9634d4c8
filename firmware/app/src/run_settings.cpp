#include "ahrs/app/run_settings.hpp"

#include "ahrs/core/refine.hpp"

namespace ahrs::app {

namespace proto = ahrs::protocol;

// cal_start's gene_mask goes to the core unchanged: the protocol (which depends on nothing) keeps
// its own constants, which must be the core's.
static_assert(proto::kAllGenes == ahrs::core::kAllGenes &&
                  proto::kGeneCount == ahrs::core::kGeneCount,
              "protocol and core gene masks differ");

const ahrs::core::GateLimits& board_gate_limits() {
  static const ahrs::core::GateLimits limits{};
  return limits;
}

ahrs::core::GaSettings ga_settings_of(const proto::CalStart& m) {
  ahrs::core::GaSettings s;
  s.population = m.population;
  s.subset = m.subset;
  s.generations = m.generations;
  s.elite = m.elite;
  s.mutation_probability = m.mutation_probability;
  s.crossover_probability = m.crossover_probability;
  s.h0 = m.h0;
  s.tolerance = m.tolerance;
  s.selection = m.selection == proto::Selection::tournament ? ahrs::core::Selection::tournament
                                                            : ahrs::core::Selection::roulette;
  s.tournament_size = m.tournament_size;
  s.bounds.bias = m.bound_bias;
  s.bounds.gain = m.bound_gain;
  s.bounds.misalignment = m.bound_misalignment;
  s.seed = m.seed;
  s.dip_weight = m.use_accelerometer ? m.accel_weight : 0.0f;
  s.gene_mask = m.gene_mask == 0 ? ahrs::core::kAllGenes : m.gene_mask;
  // The refinement takes the GA's best to the optimum: the GA's end scores only its elite. The
  // GA alone minimises the accelerometer term's noise-weighted form (half to a quarter of the
  // plain term's heading error at ±30° and ±15°); before the refinement it does not pay: the
  // refinement ends at the same optimum from either, and on the Cortex-M4F the weighted GA costs
  // 8.6e6 instructions more, over the 5e7 of the default method (bench/README.md).
  if (m.method == proto::CalMethod::on_device_ga_lm)
    s.final_scoring = ahrs::core::FinalScoring::elite;
  else
    s.noise_weighted = true;
  return s;
}

uint32_t refine_iterations_of(const proto::CalStart& m) {
  return m.method == proto::CalMethod::on_device_ga_lm ? m.refine_iterations : 0u;
}

const void* bad_method_field(const proto::CalStart& m) {
  if (!proto::is_valid(m.method)) return &m.method;
  const bool refine = m.method == proto::CalMethod::on_device_ga_lm;
  if (refine ? (m.refine_iterations < 1 || m.refine_iterations > ahrs::core::kMaxRefineIterations)
             : m.refine_iterations != 0)
    return &m.refine_iterations;
  return nullptr;
}

uint16_t resolve_gene_mask(ahrs::core::GaSettings& s, uint16_t requested,
                           const ahrs::core::Dataset& data, const ahrs::core::Normalisation& norm) {
  const uint16_t mask =
      requested != 0 ? requested
                     : ahrs::core::choose_gene_mask(data, norm, board_gate_limits(), s.dip_weight,
                                                    s.accel_tolerance);
  s.gene_mask = mask;
  return mask;
}

ahrs::core::GaSettings ga_settings_of(const proto::CalStart& m, const ahrs::core::Dataset& data,
                                      const ahrs::core::Normalisation& norm) {
  ahrs::core::GaSettings s = ga_settings_of(m);
  (void)resolve_gene_mask(s, m.gene_mask, data, norm);
  return s;
}

}  // namespace ahrs::app
