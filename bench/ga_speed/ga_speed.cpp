// GA speed on the host: one full paper-preset run (7500 generations × 32 individuals × 64
// samples = 15.36 M residuals in the search, plus the archive and the final whole-dataset
// selection) on the paper's simulated data, for:
//   direct_scalar  the plain scalar GA: the paper's formula coded straight (D - K·D - ΔX, then the
//                  norm) in the same GA loop. A baseline only: not the board's formula.
//   board_scalar   the board's code compiled for the host: quadratic-form residual, scalar.
//   <isa>_table    the fastest host paths: the board's GA loop with a vectorised evaluator and the
//                  precomputed table of normalised samples; bit-identical to board_scalar
//                  (tests/fastga).
//   engine_avx512  the host's own generation loop (daemon/fastga engine.hpp): the same
//                  core::GaState and the core's decisions, the bookkeeping vectorised too; bit-identical to
//                  board_scalar (tests/fastga).
//   bookkeeping_only  the GA loop with an evaluator that computes nothing: the floor under any
//                  evaluator, since the bookkeeping is the same serial code on every path.
// Counters: residuals/s counts the 15.36 M search residuals of the paper's figure; `ratio` is
// the speed-up over direct_scalar measured in the same run (CPU time).
//   build/bench/ga_speed/ga_speed --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "ahrs/fastga/fastga.hpp"
#include "paper_data.hpp"

using namespace ahrs;

namespace {

// The paper's formula coded straight: corrected = D - K·D - ΔX with K read from the genes for
// every sample, separate products and sums, residual 1 - |corrected|.
// (Magnitude term only: the paper preset has no accelerometer term.)
void evaluate_direct(const core::Genes* pop, uint32_t np, const core::Vec3f* x,
                     const core::Vec3f*, uint32_t nx, core::Accum* acc) {
  for (uint32_t i = 0; i < np; ++i) {
    float sse = acc[i].sse;
    for (uint32_t s = 0; s < nx; ++s) {
      const core::Vec3f c = core::correct(pop[i], x[s]);
      const float r = 1.0f - sqrtf((c.x * c.x + c.y * c.y) + c.z * c.z);
      sse = sse + r * r;
    }
    acc[i].sse = sse;
  }
}

// No arithmetic at all: each individual gets a fixed fitness by its index. What remains is the
// GA's own bookkeeping (subset draws, selection, crossover, mutation, elite), the serial part that
// every path shares and that bounds any evaluator's speed-up (Amdahl).
void evaluate_nothing(const core::Genes*, uint32_t np, const core::Vec3f*, const core::Vec3f*,
                      uint32_t nx, core::Accum* acc) {
  for (uint32_t i = 0; i < np; ++i) acc[i].sse += static_cast<float>(nx) * (1.0f + 0.01f * i);
}

const test::PaperData& data() {
  static const test::PaperData d = test::paper_data(1);
  return d;
}

void run(benchmark::State& state, const std::string& name, core::PopulationEvaluator e,
         bool table, bool engine) {
  const core::Dataset& d = *data().data;
  core::Normalisation n{};
  if (core::normalise_sphere_fit(d, n) != core::Status::ok) {
    state.SkipWithError("normalisation failed");
    return;
  }
  const core::GaSettings s = core::preset_paper();
  fastga::RunOptions o;
  o.evaluator = {name.c_str(), e};
  o.sample_table = table;
  o.engine = engine;
  if (engine && !fastga::uses_engine(s, o)) {
    state.SkipWithError("the engine needs AVX-512F");
    return;
  }
  core::GaResult r{};
  for (auto _ : state) {
    if (fastga::run_ga(d, n, s, r, o) != core::Status::ok) {
      state.SkipWithError("GA failed");
      return;
    }
    benchmark::DoNotOptimize(r);
  }
  const double search = double(s.generations) * s.population * s.subset;
  state.counters["residuals/s"] =
      benchmark::Counter(search * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["sse"] = r.fitness.sse;
}

// Speed-up over direct_scalar (registered first), by CPU time so that other load on the machine
// does not distort it, per aggregate (mean, median, ...) when repetitions are asked for.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> copy = runs;
    for (Run& r : copy) {
      const double t = r.GetAdjustedCPUTime();
      const std::string kind = r.aggregate_name;
      if (r.benchmark_name().find("direct_scalar") != std::string::npos) baseline_[kind] = t;
      const auto it = baseline_.find(kind);
      if (it != baseline_.end() && t > 0) r.counters["ratio"] = it->second / t;
    }
    ConsoleReporter::ReportRuns(copy);
  }

 private:
  std::map<std::string, double> baseline_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("paper_preset/direct_scalar", run, "direct", evaluate_direct,
                               false, false)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("paper_preset/board_scalar", run, "scalar",
                               core::evaluate_population_scalar, false, false)
      ->Unit(benchmark::kMillisecond);
  for (const auto& e : fastga::available_evaluators()) {
    if (std::string(e.name) == "scalar") continue;
    benchmark::RegisterBenchmark(("paper_preset/" + std::string(e.name) + "_table").c_str(), run,
                                 e.name, e.function, true, false)
        ->Unit(benchmark::kMillisecond);
  }
  if (fastga::uses_engine(core::preset_paper(), fastga::RunOptions{}))
    benchmark::RegisterBenchmark("paper_preset/engine_avx512", run, "engine", nullptr, true, true)
        ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("paper_preset/bookkeeping_only", run, "none", evaluate_nothing,
                               true, false)
      ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
