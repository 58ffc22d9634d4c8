// Internal: the host's fast GA engine. It runs the core's own state, core::GaState, with the
// core's own steps (ga_start, the PRNG, the archive, ga_finish) through a generation loop of its
// own that takes the same decisions in the same order, so the result is bit-identical to
// core::ga_step (tests/fastga).
//
// Why a loop of its own: with a vectorised evaluator the GA's bookkeeping, not the arithmetic,
// was most of a host run (bench/ga_speed bookkeeping_only), and that bookkeeping is serial,
// branchy code (roulette searches, mutation loops) that the board needs and the host does not.
// The engine separates what depends only on the random stream (the subset, the roulette numbers,
// crossover cuts and mutations, drawn in the core's exact order) from what depends on the fitness
// (the parents), keeps the population gene by gene in vector registers, and breeds all children
// at once with permutes and masks: no per-child branch is left.
#pragma once
#include <cstdint>

#include "ahrs/core/ga.hpp"

namespace ahrs::fastga::detail {

// Whether the engine runs these settings: roulette selection and at most 32 individuals bred
// per generation (elite plus pairs; two 16-lane registers). Otherwise run_ga uses GaRun::step.
bool engine_supports(const core::GaSettings& s);

// The whole run, start to finish, on the AVX-512 engine. `field` and `gravity` are the sample
// table (GaRun::set_sample_table); gravity may be null without the accelerometer term. Only
// called where the CPU has AVX-512F and engine_supports(settings).
[[nodiscard]] core::Status run_engine_avx512(const core::Dataset& data,
                                             const core::Normalisation& norm,
                                             const core::GaSettings& settings,
                                             const core::Vec3f* field,
                                             const core::Vec3f* gravity, core::GaResult& out);

}  // namespace ahrs::fastga::detail
