// The host's fast GA: the board's GA (ahrs_core) with a vectorised population evaluator and a
// precomputed table of normalised samples. Bit-identical to the board by construction: the GA loop, the PRNG
// and every decision are the core's own code, and the evaluators compute each individual in its
// own vector lane with exactly the scalar sequence of IEEE operations (the same fused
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
};

// Runs a whole GA on the host; the result is bit-identical to the board's for the same inputs.
[[nodiscard]] core::Status run_ga(const core::Dataset& data, const core::Normalisation& norm,
                                  const core::GaSettings& settings, core::GaResult& out,
                                  const RunOptions& options = RunOptions{});

}  // namespace ahrs::fastga
