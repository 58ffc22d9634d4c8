// The host's fast GA: the board's GA (ahrs_core) with a vectorised population evaluator and a
// precomputed table of normalised samples, and where the CPU allows, the engine: the same
// core::GaState run through a vectorised generation loop that takes the core's decisions in the
// core's order. Bit-identical to the board: the PRNG, ga_start and ga_finish are the core's own
// code, and every vector lane runs exactly the scalar sequence of IEEE operations (the same fused
// multiply-adds, no reordering).
// tests/fastga asserts the identity over several seeds and presets.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ahrs/core/ga.hpp"

namespace ahrs::fastga {

struct Evaluator {
  const char* name;                   // "scalar", "avx2", "avx512"
  core::PopulationEvaluator function;
};

// Every evaluator this CPU can run, slowest first; scalar is always there.
std::vector<Evaluator> available_evaluators();

// The fastest evaluator this CPU supports.
Evaluator fastest_evaluator();

// Options of one host run.
struct RunOptions {
  Evaluator evaluator = fastest_evaluator();
  bool sample_table = true;  // normalise every sample once instead of per generation
  // The host's own generation loop (src/engine.hpp) where it can run: AVX-512F, the sample
  // table, roulette selection, at most 32 individuals bred. It replaces `evaluator` for the
  // search; elsewhere, or when false, the core's GaRun::step runs with `evaluator`.
  bool engine = true;
};

// Whether run_ga with these options and settings runs the engine.
bool uses_engine(const core::GaSettings& settings, const RunOptions& options);

// What run_ga runs for these settings and options, for reports: "engine-avx512", or the
// evaluator's name ("avx512", "avx2", "scalar") under the core's generation loop.
const char* path_name(const core::GaSettings& settings, const RunOptions& options = RunOptions{});

// Runs a whole GA on the host; the result is bit-identical to the board's for the same inputs.
[[nodiscard]] core::Status run_ga(const core::Dataset& data, const core::Normalisation& norm,
                                  const core::GaSettings& settings, core::GaResult& out,
                                  const RunOptions& options = RunOptions{});

}  // namespace ahrs::fastga
