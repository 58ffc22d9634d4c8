#include "replay.hpp"

#include <bit>
#include <cmath>
#include <chrono>
#include <cstdio>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "ahrs/fastga/fastga.hpp"
#include "ahrs/fastga/replay.hpp"
#include "ahrs/hostcal/dataset.hpp"

namespace ahrs::ahrsd {
namespace {


std::string hex(float v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", std::bit_cast<uint32_t>(v));
  return buf;
}

// The values compared so far, board and host side by side with their bits, and the names of
// those that differ.
struct Comparison {
  bool identical = true;
  ojson differences = ojson::array();

  void differ(const char* what) {
    identical = false;
    differences.push_back(what);
  }
  ojson operator()(const char* name, float board, float host) {
    const bool same = std::bit_cast<uint32_t>(board) == std::bit_cast<uint32_t>(host);
    if (!same) differ(name);
    return ojson{{"name", name},          {"board", static_cast<double>(board)},
                 {"host", static_cast<double>(host)}, {"board_bits", hex(board)},
                 {"host_bits", hex(host)}, {"identical", same}};
  }
};

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

proto::CalStart cal_start_of(const core::GaSettings& g, proto::CalStart m) {
  m.population = static_cast<uint16_t>(g.population);
  m.subset = static_cast<uint16_t>(g.subset);
  m.generations = g.generations;
  m.elite = static_cast<uint16_t>(g.elite);
  m.mutation_probability = g.mutation_probability;
  m.crossover_probability = g.crossover_probability;
  m.h0 = g.h0;
  m.tolerance = g.tolerance;
  m.selection = g.selection == core::Selection::tournament ? proto::Selection::tournament
                                                           : proto::Selection::roulette;
  m.tournament_size = static_cast<uint16_t>(g.tournament_size);
  m.bound_bias = g.bounds.bias;
  m.bound_gain = g.bounds.gain;
  m.bound_misalignment = g.bounds.misalignment;
  m.seed = g.seed;
  m.use_accelerometer = g.dip_weight > 0.0f;
  m.accel_weight = g.dip_weight;
  return m;
}

std::unique_ptr<core::Dataset> make_dataset() { return std::make_unique<core::Dataset>(); }

namespace {

// What the replay did: its status, the GA path, its time, and the vertical fit of a
// cal_start_vertical run.
ojson replay_summary(const fastga::ReplayedRun& run, std::optional<float> sin_inclination,
                     double ms) {
  ojson out = {{"status", core::status_text(run.status)},
               {"evaluator", fastga::path_name(run.settings)},
               {"elapsed_ms", ms}};
  if (!sin_inclination) return out;
  if (run.vertical_fitted())
    out["vertical"] = {{"sin_inclination", *sin_inclination}, {"passes", run.vertical.passes},
                       {"joint_passes", run.vertical.joint_passes},
                       {"samples", run.vertical.samples}, {"dip_sine_rms", run.vertical.rms}};
  else
    out["vertical"] = run.gene_mask == core::kYawGenes
                          ? "not fitted: " + std::string(core::status_text(run.status))
                          : std::string("not fitted: the run's model fits the vertical axis");
  return out;
}

// The genes, the normalisation and the fitness, board against host.
void compare_result(const proto::CalResult& board, const core::GaResult& host, Comparison& c,
                    ojson& out) {
  ojson genes = ojson::array();
  for (int i = 0; i < core::kGeneCount; ++i)
    genes.push_back(c(core::kGeneNames[i], board.genes[i], host.genes.s[i]));
  ojson normalisation = ojson::array();
  const char* centre_names[3] = {"centre_x", "centre_y", "centre_z"};
  for (int i = 0; i < 3; ++i)
    normalisation.push_back(c(centre_names[i], board.centre[i], host.norm.centre[i]));
  normalisation.push_back(c("scale", board.scale, host.norm.scale));
  ojson fitness = ojson::array();
  fitness.push_back(c("sse", board.sse, host.fitness.sse));
  fitness.push_back(c("rms", board.rms, host.fitness.rms));
  fitness.push_back(c("mean_abs", board.mean_abs, host.fitness.mean_abs));
  out["genes"] = genes;
  out["normalisation"] = normalisation;
  out["fitness"] = fitness;
}

// The refinement: the GA's genes before it, its objective at both ends, the trials made.
ojson compare_refinement(const proto::CalResult& board, const fastga::ReplayedRun& run,
                         proto::CalMethod method, Comparison& c) {
  const bool on = run.refine_iterations > 0;
  const core::RefineResult& refined = run.refine;
  ojson ga_genes = ojson::array();
  for (int i = 0; i < core::kGeneCount; ++i) {
    const std::string name = std::string("ga_") + core::kGeneNames[i];
    ga_genes.push_back(c(name.c_str(), board.ga_genes[i],
                         on ? refined.start_genes.s[i] : run.result.genes.s[i]));
  }
  ojson out = ojson::object();
  out["method"] = on ? "on_device_ga_lm" : "on_device_ga";
  out["ga_genes"] = ga_genes;
  out["objective"] = c("objective", board.objective, on ? refined.objective : 0.0f);
  out["ga_objective"] =
      c("ga_objective", board.ga_objective, on ? refined.start_objective : 0.0f);
  out["trials"] = {{"board", board.refine_trials}, {"host", refined.iterations}};
  out["accepted"] = refined.accepted;
  if (board.refine_trials != refined.iterations || board.method != method) c.differ("refinement");
  return out;
}

// The reference optimum on the same data: how far the board's result is from lm's.
ojson reference_of(const core::Dataset& data, const core::Normalisation& norm,
                   const proto::CalResult& board) {
  const auto t1 = std::chrono::steady_clock::now();
  const auto samples = hostcal::normalised_samples(data, norm);
  const est::Fit lm = est::fit_lm(samples, est::LmOptions{});
  ojson ref{{"method", "lm"}, {"elapsed_ms", elapsed_ms(t1)}};
  if (!lm.ok()) {
    ref["error"] = lm.why();
    return ref;
  }
  const double board_sse = static_cast<double>(board.sse);
  double max_gene_diff = 0.0;
  for (int i = 0; i < core::kGeneCount; ++i) {
    const double d = std::abs(static_cast<double>(board.genes[i]) - lm.genes[i]);
    if (d > max_gene_diff) max_gene_diff = d;
  }
  ref["sse"] = lm.sse;
  ref["rms"] = lm.rms;
  ref["solution"] = lm.genes;
  ref["board_sse"] = board_sse;
  ref["sse_ratio"] = lm.sse > 0.0 ? ojson(board_sse / lm.sse) : ojson(nullptr);
  ref["sse_excess_percent"] =
      lm.sse > 0.0 ? ojson((board_sse / lm.sse - 1.0) * 100.0) : ojson(nullptr);
  ref["max_gene_difference"] = max_gene_diff;
  return ref;
}

}  // namespace

Verification verify_run(const core::Dataset& data, const proto::DatasetInfo& info,
                        const proto::CalResult& board, std::optional<float> sin_inclination) {
  Verification v;
  ojson& out = v.report;
  const auto t0 = std::chrono::steady_clock::now();
  // The board's run again, with the board's own code on the same dataset (fastga/replay.hpp).
  const fastga::ReplayedRun run = fastga::replay_run(data, info.settings, sin_inclination);
  out["replay"] = replay_summary(run, sin_inclination, elapsed_ms(t0));
  // The board's finish() reports mirror and degenerate solutions with their result (its gate
  // refuses them): the replay compares those too.
  const core::Status gs = run.status;
  if (gs != core::Status::ok && gs != core::Status::mirror_solution &&
      gs != core::Status::degenerate_solution) {
    out["identical"] = false;
    out["differences"] = ojson::array({"replay"});
    out["error"] = std::string("the host replay could not run: ") + core::status_text(gs);
    return v;
  }
  const core::GaResult& host = run.result;
  Comparison c;
  ojson compared = ojson::object();
  compare_result(board, host, c, compared);
  if (board.generations != host.generations || board.seed != host.seed) c.differ("settings");
  if (board.gene_mask != run.gene_mask) c.differ("gene_mask");
  compared["refinement"] = compare_refinement(board, run, info.settings.method, c);
  v.identical = c.identical;
  out["identical"] = c.identical;
  out["differences"] = c.differences;
  for (auto& [key, value] : compared.items()) out[key] = value;
  out["generations"] = {{"board", board.generations}, {"host", host.generations}};
  out["seed"] = {{"board", board.seed}, {"host", host.seed}};
  out["gene_mask"] = {{"board", board.gene_mask}, {"host", run.gene_mask}};
  out["accelerometer_term"] = {{"used", run.settings.dip_weight > 0.0f},
                               {"weight", static_cast<double>(run.settings.dip_weight)}};
  out["reference"] = reference_of(data, host.norm, board);
  return v;
}

HostFit host_fit(const core::Dataset& data, const std::string& method, const core::GaSettings& ga) {
  HostFit f;
  f.method = method;
  const auto t0 = std::chrono::steady_clock::now();
  const core::Status ns = core::normalise_sphere_fit(data, f.norm);
  if (ns != core::Status::ok) {
    f.error =
        Error(Fault::failed, std::string("cannot normalise the samples: ") + core::status_text(ns));
    return f;
  }
  if (method == "ga") {
    core::GaResult r{};
    const core::Status st = fastga::run_ga(data, f.norm, ga, r);
    if (st != core::Status::ok) {
      f.error = Error(Fault::failed, std::string("the GA failed: ") + core::status_text(st));
      return f;
    }
    f.genes = r.genes;
    f.generations = r.generations;
    f.seed = r.seed;
  } else {
    const auto samples = hostcal::normalised_samples(data, f.norm);
    const est::Fit fit = method == "lm" ? est::fit_lm(samples, est::LmOptions{})
                                        : est::fit_rls(samples, est::RlsOptions{});
    if (!fit.ok()) {
      f.error = Error(Fault::failed, method + " failed: " + fit.why());
      return f;
    }
    for (int i = 0; i < core::kGeneCount; ++i) f.genes.s[i] = static_cast<float>(fit.genes[i]);
    f.extra = fit.extra;
    f.extra["iterations"] = fit.iterations;
  }
  f.fitness = core::dataset_fitness(f.genes, data, f.norm);
  f.elapsed_ms = elapsed_ms(t0);
  return f;
}

uint16_t host_gene_mask(const std::string& method) {
  if (method == "rls") return est::kRlsGenes;
  return proto::kAllGenes;
}

proto::CalSet host_upload_of(const HostFit& fit, uint32_t dataset_id) {
  proto::CalSet set;
  set.params.source = proto::CalSource::host_upload;
  set.params.method = fit.method == "ga"   ? proto::FitMethod::ga
                      : fit.method == "lm" ? proto::FitMethod::lm
                                           : proto::FitMethod::rls;
  set.params.gene_mask = host_gene_mask(fit.method);
  for (int i = 0; i < 9; ++i) set.params.genes[i] = fit.genes.s[i];
  for (int i = 0; i < 3; ++i) set.params.centre[i] = fit.norm.centre[i];
  set.params.scale = fit.norm.scale;
  set.params.rms = fit.fitness.rms;
  set.params.dataset_id = dataset_id;
  return set;
}

}  // namespace ahrs::ahrsd
