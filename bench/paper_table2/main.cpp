// paper_table2: Table 2 of Chekhov et al. reproduced on the paper's simulated data (section 5).
// For each seed: ahrs_sim's paper data quantised to int16 counts (paper_data.hpp), the core's
// sphere-fit normalisation, then
//   ga   the core's GaRun with preset_paper() and that seed (float, as on the board),
//   rls  the paper's RLS on its 6-coefficient linearised model (daemon/estimators),
//   lm   Levenberg-Marquardt over all nine parameters (daemon/estimators);
// every fit converted from normalised units back to the input units by hostcal (as magcal does),
// where the truth is the correction K = I/6, ΔX = 5/12·(1,1,1). Prints the mean |error| over the seeds per component
// and mean |1 - |X||, beside the paper's numbers, and the verdict against the targets.
// Exit status: 0 all targets met, 1 a target missed, 2 bad options or a failed run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "ahrs/hostcal/correction.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "paper_data.hpp"

namespace {

using ahrs::est::Genes9;
using Clock = std::chrono::steady_clock;

// Table rows: bias Δx0..2, gain k00, k11, k22, misalignment k10, k20, k21 (gene indices).
constexpr int kRowGene[9] = {0, 1, 2, 3, 5, 8, 4, 6, 7};
constexpr const char* kRowName[9] = {"bias  dx0", "bias  dx1", "bias  dx2",
                                     "gain  k00", "gain  k11", "gain  k22",
                                     "misal k10", "misal k20", "misal k21"};
// The paper's Table 2 (negative: not estimated), then its fitness row.
constexpr double kPaperRls[10] = {0.001, 0.001, 0.001, 0.020, 0.033, 0.034, -1, -1, -1, 0.031};
constexpr double kPaperGa[10] = {0.025, 0.023, 0.015, 0.082, 0.018, 0.021,
                                 0.023, 0.024, 0.025, 0.039};

using ahrs::hostcal::Correction;

// |fit - truth| per gene, in the paper's order, in input units.
std::array<double, 9> errors(const Correction& f, const Correction& t) {
  return {std::abs(f.bias[0] - t.bias[0]), std::abs(f.bias[1] - t.bias[1]),
          std::abs(f.bias[2] - t.bias[2]), std::abs(f.K[0][0] - t.K[0][0]),
          std::abs(f.K[1][0] - t.K[1][0]), std::abs(f.K[1][1] - t.K[1][1]),
          std::abs(f.K[2][0] - t.K[2][0]), std::abs(f.K[2][1] - t.K[2][1]),
          std::abs(f.K[2][2] - t.K[2][2])};
}

// Mean |1 - |X - K·X - bias|| over the dataset's samples in input units.
double mean_abs_residual(const Correction& f, const ahrs::core::Dataset& data, double unit) {
  double sum = 0.0;
  for (uint32_t i = 0; i < data.count; ++i) {
    ahrs::hostcal::Vec3d x;
    for (int j = 0; j < 3; ++j) x[j] = data.samples[i].mag[j] * unit;
    const auto c = ahrs::hostcal::apply_correction(f, x);
    sum += std::abs(1.0 - std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]));
  }
  return sum / data.count;
}

// One method's outcome on one seed, in input units.
struct Run {
  std::string error;  // empty when the fit succeeded
  std::array<double, 9> err{};
  double residual = 0.0;  // mean |1 - |X||
  double ms = 0.0;
};

Run failed(std::string why) {
  Run r;
  r.error = std::move(why);
  return r;
}

// The fit converted to input units with hostcal's conversion, the one magcal and the daemon use.
Run evaluate(const Genes9& g, const ahrs::core::Normalisation& norm,
             const ahrs::core::Dataset& data, double unit, double ms) {
  const Correction f = ahrs::hostcal::genes_to_input(g, norm, unit);
  Run r;
  r.err = errors(f, ahrs::bench::paper_truth());
  r.residual = mean_abs_residual(f, data, unit);
  r.ms = ms;
  return r;
}

struct Stats {
  explicit Stats(std::string n) : name(std::move(n)) {}
  std::string name;
  std::array<double, 9> error_sum{};
  double residual_sum = 0.0, ms_sum = 0.0;
  int runs = 0;
  std::vector<std::string> failures;

  void add(const Run& r, const std::string& tag) {
    if (!r.error.empty()) {
      failures.push_back(tag + r.error);
      return;
    }
    for (int i = 0; i < 9; ++i) error_sum[i] += r.err[i];
    residual_sum += r.residual;
    ms_sum += r.ms;
    ++runs;
  }
  double mean(int gene) const { return runs ? error_sum[gene] / runs : NAN; }
  // Largest mean |error| over table rows [first_row, first_row + rows).
  double worst(int first_row, int rows) const {
    double w = 0.0;
    for (int r = first_row; r < first_row + rows; ++r) w = std::max(w, mean(kRowGene[r]));
    return w;
  }
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The board's settings for a cal_start of the paper's preset (app::ga_settings_of); refine > 0:
// the default on-device method, the GA with kOnboardGenerations and then the board's
// refinement in at most `refine` trials.
ahrs::core::GaSettings board_settings(uint64_t seed, uint32_t refine) {
  ahrs::protocol::CalStart m;
  // The preset as the host sends it: the message's own default gain bound (0.5) is not the
  // preset's (0.9); its other GA fields' defaults are.
  m.bound_gain = ahrs::core::preset_paper().bounds.gain;
  m.seed = seed;
  if (refine > 0) {
    m.method = ahrs::protocol::CalMethod::on_device_ga_lm;
    m.refine_iterations = static_cast<uint16_t>(refine);
    m.generations = ahrs::core::kOnboardGenerations;
  }
  return ahrs::app::ga_settings_of(m);
}

Run run_ga(ahrs::core::GaRun& run, const ahrs::core::Dataset& data,
           const ahrs::core::Normalisation& norm, uint64_t seed, double unit,
           uint32_t refine = 0) {
  const ahrs::core::GaSettings settings = board_settings(seed, refine);
  const auto t0 = Clock::now();
  ahrs::core::GaResult result{};
  ahrs::core::Status st = run.start(data, norm, settings);
  if (st == ahrs::core::Status::ok) {
    run.step(settings.generations);
    st = run.finish(result);
  }
  ahrs::core::RefineResult refined{};
  if (refine > 0) st = ahrs::core::refine_ga_result(data, settings, refine, st, result, refined);
  const double ms = ms_since(t0);
  if (st != ahrs::core::Status::ok) return failed(ahrs::core::status_text(st));
  Genes9 g;
  for (int j = 0; j < 9; ++j) g[j] = result.genes.s[j];
  return evaluate(g, norm, data, unit, ms);
}

template <class F>
Run run_estimator(F fit, const ahrs::core::Dataset& data, const ahrs::core::Normalisation& norm,
                  double unit) {
  const auto samples = ahrs::hostcal::normalised_samples(data, norm);
  const auto t0 = Clock::now();
  const ahrs::est::Fit f = fit(samples);
  const double ms = ms_since(t0);
  if (!f.ok()) return failed(f.why());
  return evaluate(f.genes, norm, data, unit, ms);
}

double largest(const Run& r, int rows) {
  if (!r.error.empty()) return NAN;
  double w = 0.0;
  for (int row = 0; row < rows; ++row) w = std::max(w, r.err[kRowGene[row]]);
  return w;
}

void print_cell(double v) {
  if (v < 0 || std::isnan(v)) std::printf("  %8s", "-");
  else std::printf("  %8.4f", v);
}

// The four methods' statistics over the seeds.
struct Table {
  Stats ga{"ga"}, galm{"ga+lm"}, rls{"rls"}, lm{"lm"};
};

// One seed: its dataset and normalisation, then every method into the table (with per_seed its
// largest errors printed). False after saying why the seed has no dataset.
bool run_seed(uint64_t seed, double unit, bool per_seed, ahrs::core::Dataset& data,
              ahrs::core::GaRun& run, Table& t) {
  const auto seed_text = std::to_string(seed);
  if (std::string why; !ahrs::bench::paper_dataset(seed, unit, data, why)) {
    std::fprintf(stderr, "paper_table2: seed %s: %s\n", seed_text.c_str(), why.c_str());
    return false;
  }
  ahrs::core::Normalisation norm{};
  if (const auto st = ahrs::core::normalise_sphere_fit(data, norm);
      st != ahrs::core::Status::ok) {
    std::fprintf(stderr, "paper_table2: seed %s: sphere fit: %s\n", seed_text.c_str(),
                 ahrs::core::status_text(st));
    return false;
  }
  const Run g = run_ga(run, data, norm, seed, unit);
  const Run gl = run_ga(run, data, norm, seed, unit, ahrs::core::kOnboardRefineIterations);
  const Run r = run_estimator(
      [](auto s) { return ahrs::est::fit_rls(s, ahrs::est::RlsOptions{}); }, data, norm, unit);
  const Run l = run_estimator(
      [](auto s) { return ahrs::est::fit_lm(s, ahrs::est::LmOptions{}); }, data, norm, unit);
  const std::string tag = "seed " + seed_text + ": ";
  t.ga.add(g, tag);
  t.galm.add(gl, tag);
  t.rls.add(r, tag);
  t.lm.add(l, tag);
  if (per_seed)
    std::printf("seed %3s largest |error|: ga %.4f  ga+lm %.4f  rls (bias) %.4f  lm %.4f\n",
                seed_text.c_str(), largest(g, 9), largest(gl, 9), largest(r, 3), largest(l, 9));
  return true;
}

// The table beside the paper's: mean |error| per component, the fitness and the time per run.
void print_table(const Table& t, uint32_t samples, double unit, uint64_t first_seed, int seeds) {
  const Correction truth = ahrs::bench::paper_truth();
  std::printf("Table 2 reproduced: the paper's simulated data (section 5, ahrs_sim), %u samples "
              "quantised to %g per count,\nseeds %llu..%llu; mean |error| over the seeds against "
              "the correction K = %.6f*I, dX = %.6f*(1,1,1).\n\n",
              samples, unit, static_cast<unsigned long long>(first_seed),
              static_cast<unsigned long long>(first_seed + seeds - 1), truth.K[0][0],
              truth.bias[0]);
  std::printf("%-20s  %8s  %8s  %8s  %8s  %8s  %8s\n", "component", "paperRLS", "paperGA", "rls",
              "ga", "ga+lm", "lm");
  for (int row = 0; row < 9; ++row) {
    const int g = kRowGene[row];
    std::printf("%-20s", kRowName[row]);
    print_cell(kPaperRls[row]);
    print_cell(kPaperGa[row]);
    print_cell(row >= 6 ? -1.0 : t.rls.mean(g));  // rls does not estimate misalignment
    print_cell(t.ga.mean(g));
    print_cell(t.galm.mean(g));
    print_cell(t.lm.mean(g));
    std::printf("\n");
  }
  std::printf("%-20s", "fitness mean|1-|X||");
  print_cell(kPaperRls[9]);
  print_cell(kPaperGa[9]);
  for (const Stats* m : {&t.rls, &t.ga, &t.galm, &t.lm})
    print_cell(m->runs ? m->residual_sum / m->runs : NAN);
  std::printf("\n%-20s  %8s  %8s", "time per run (ms)", "", "");
  for (const Stats* m : {&t.rls, &t.ga, &t.galm, &t.lm})
    print_cell(m->runs ? m->ms_sum / m->runs : NAN);
  std::printf("\n\n");
}

// One method's verdict against its target; whether it passed.
bool verdict(const Stats& m, const char* target, double worst, double limit, int seeds) {
  const bool pass = m.failures.empty() && worst <= limit;
  std::printf("%-5s %-40s largest mean %.5f  %s", m.name.c_str(), target, worst,
              pass ? "PASS" : "FAIL");
  if (!m.failures.empty()) std::printf(" (%zu of %d runs failed)", m.failures.size(), seeds);
  std::printf("\n");
  for (const std::string& f : m.failures) std::printf("     %s\n", f.c_str());
  return pass;
}

// Every method against its target; whether all passed.
bool print_verdicts(const Table& t, int seeds) {
  bool all = verdict(t.ga, "<= 0.006 on every component", t.ga.worst(0, 9), 0.006, seeds);
  all = verdict(t.lm, "<= 0.002 on every component", t.lm.worst(0, 9), 0.002, seeds) && all;
  // The default on-device method against the host's best, component by component.
  double ratio = 0.0;
  for (int row = 0; row < 9; ++row)
    ratio = std::max(ratio, t.galm.mean(kRowGene[row]) / t.lm.mean(kRowGene[row]));
  all = verdict(t.galm, "every component <= 1.25 x lm's (ratio)", ratio, 1.25, seeds) && all;
  // "Near the paper's 0.001": within a factor of two of the printed value.
  all = verdict(t.rls, "bias near the paper's 0.001 (<= 0.002)", t.rls.worst(0, 3), 0.002,
                seeds) &&
        all;
  std::printf("note: rls fits the paper's linearised model by algebraic least squares, whose noise "
              "in x0², x1², x2²\nbiases it by O(σ²): about +0.0023 on dx2 and -0.0045 on k22 at "
              "σ = 0.024, a quarter of that at σ/2.\n");
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Table 2 of the paper reproduced: ga, rls and lm on its simulated data"};
  uint64_t first_seed = 1;
  int seeds = 20;
  bool per_seed = false;
  app.add_option("--first-seed", first_seed, "first seed (data and GA)")->capture_default_str();
  app.add_option("--seeds", seeds, "number of seeds")->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_flag("--per-seed", per_seed, "print every seed's largest error per method");
  CLI11_PARSE(app, argc, argv);

  const double unit = ahrs::bench::kPaperUnit;
  Table table;
  auto data = std::make_unique<ahrs::core::Dataset>();
  auto run = std::make_unique<ahrs::core::GaRun>();  // ~15 KB: off the stack
  for (int k = 0; k < seeds; ++k)
    if (!run_seed(first_seed + static_cast<uint64_t>(k), unit, per_seed, *data, *run, table))
      return 2;
  if (per_seed) std::printf("\n");
  print_table(table, data->count, unit, first_seed, seeds);
  return print_verdicts(table, seeds) ? 0 : 1;
}
