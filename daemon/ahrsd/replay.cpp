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

// One compared value: board and host side by side, with their bits.
ojson compare(const char* name, float board, float host, bool& identical, ojson& differences) {
  const bool same = std::bit_cast<uint32_t>(board) == std::bit_cast<uint32_t>(host);
  if (!same) {
    identical = false;
    differences.push_back(name);
  }
  return ojson{{"name", name},          {"board", static_cast<double>(board)},
               {"host", static_cast<double>(host)}, {"board_bits", hex(board)},
               {"host_bits", hex(host)}, {"identical", same}};
}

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

Verification verify_run(const core::Dataset& data, const proto::DatasetInfo& info,
                        const proto::CalResult& board, std::optional<float> sin_inclination) {
  Verification v;
  ojson& out = v.report;
  const auto t0 = std::chrono::steady_clock::now();
  // The board's run again, with the board's own code on the same dataset (fastga/replay.hpp).
  const fastga::ReplayedRun run = fastga::replay_run(data, info.settings, sin_inclination);
  const core::GaSettings& settings = run.settings;
  const core::GaResult& host = run.result;
  const core::RefineResult& refined = run.refine;
  const uint32_t refine_iterations = run.refine_iterations;
  const uint16_t host_mask = run.gene_mask;
  const core::Status gs = run.status;
  out["replay"] = {{"status", core::status_text(gs)},
                   {"evaluator", fastga::path_name(settings)},
                   {"elapsed_ms", elapsed_ms(t0)}};
  if (sin_inclination)
    out["replay"]["vertical"] =
        run.vertical_fitted()
            ? ojson{{"sin_inclination", *sin_inclination}, {"passes", run.vertical.passes},
                    {"joint_passes", run.vertical.joint_passes},
                    {"samples", run.vertical.samples}, {"dip_sine_rms", run.vertical.rms}}
            : ojson(host_mask == core::kYawGenes
                        ? "not fitted: " + std::string(core::status_text(gs))
                        : std::string("not fitted: the run's model fits the vertical axis"));
  // The board's finish() reports mirror and degenerate solutions with their result (its gate
  // refuses them): the replay compares those too.
  const bool ran = gs == core::Status::ok || gs == core::Status::mirror_solution ||
                   gs == core::Status::degenerate_solution;
  if (!ran) {
    out["identical"] = false;
    out["differences"] = ojson::array({"replay"});
    out["error"] = std::string("the host replay could not run: ") + core::status_text(gs);
    return v;
  }
  bool identical = true;
  ojson differences = ojson::array();
  ojson genes = ojson::array();
  for (int i = 0; i < core::kGeneCount; ++i)
    genes.push_back(compare(core::kGeneNames[i], board.genes[i], host.genes.s[i], identical, differences));
  ojson normalisation = ojson::array();
  const char* centre_names[3] = {"centre_x", "centre_y", "centre_z"};
  for (int i = 0; i < 3; ++i)
    normalisation.push_back(
        compare(centre_names[i], board.centre[i], host.norm.centre[i], identical, differences));
  normalisation.push_back(compare("scale", board.scale, host.norm.scale, identical, differences));
  ojson fitness = ojson::array();
  fitness.push_back(compare("sse", board.sse, host.fitness.sse, identical, differences));
  fitness.push_back(compare("rms", board.rms, host.fitness.rms, identical, differences));
  fitness.push_back(
      compare("mean_abs", board.mean_abs, host.fitness.mean_abs, identical, differences));
  if (board.generations != host.generations || board.seed != host.seed) {
    identical = false;
    differences.push_back("settings");
  }
  if (board.gene_mask != host_mask) {
    identical = false;
    differences.push_back("gene_mask");
  }
  // The refinement: the GA's genes before it, its objective at both ends, the trials made.
  ojson refinement = ojson::object();
  {
    ojson ga_genes = ojson::array();
    for (int i = 0; i < core::kGeneCount; ++i) {
      const std::string name = std::string("ga_") + core::kGeneNames[i];
      ga_genes.push_back(compare(name.c_str(), board.ga_genes[i],
                                 refine_iterations > 0 ? refined.start_genes.s[i] : host.genes.s[i],
                                 identical, differences));
    }
    const bool on = refine_iterations > 0;
    refinement["method"] = on ? "on_device_ga_lm" : "on_device_ga";
    refinement["ga_genes"] = ga_genes;
    refinement["objective"] = compare("objective", board.objective, on ? refined.objective : 0.0f,
                                      identical, differences);
    refinement["ga_objective"] =
        compare("ga_objective", board.ga_objective, on ? refined.start_objective : 0.0f, identical,
                differences);
    refinement["trials"] = {{"board", board.refine_trials}, {"host", refined.iterations}};
    refinement["accepted"] = refined.accepted;
    if (board.refine_trials != refined.iterations ||
        board.method != info.settings.method) {
      identical = false;
      differences.push_back("refinement");
    }
  }
  v.identical = identical;
  out["identical"] = identical;
  out["differences"] = differences;
  out["genes"] = genes;
  out["normalisation"] = normalisation;
  out["fitness"] = fitness;
  out["refinement"] = refinement;
  out["generations"] = {{"board", board.generations}, {"host", host.generations}};
  out["seed"] = {{"board", board.seed}, {"host", host.seed}};
  out["gene_mask"] = {{"board", board.gene_mask}, {"host", host_mask}};
  out["accelerometer_term"] = {{"used", settings.dip_weight > 0.0f},
                               {"weight", static_cast<double>(settings.dip_weight)}};

  // The reference optimum on the same data: how far the board's GA is from it.
  const auto t1 = std::chrono::steady_clock::now();
  const auto samples = hostcal::normalised_samples(data, host.norm);
  const est::Fit lm = est::fit_lm(samples, est::LmOptions{});
  ojson ref{{"method", "lm"}, {"elapsed_ms", elapsed_ms(t1)}};
  if (lm.ok()) {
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
  } else {
    ref["error"] = lm.error;
  }
  out["reference"] = ref;
  return v;
}

HostFit host_fit(const core::Dataset& data, const std::string& method, const core::GaSettings& ga) {
  HostFit f;
  f.method = method;
  const auto t0 = std::chrono::steady_clock::now();
  const core::Status ns = core::normalise_sphere_fit(data, f.norm);
  if (ns != core::Status::ok) {
    f.error = std::string("cannot normalise the samples: ") + core::status_text(ns);
    return f;
  }
  if (method == "ga") {
    core::GaResult r{};
    const core::Status st = fastga::run_ga(data, f.norm, ga, r);
    if (st != core::Status::ok) {
      f.error = std::string("the GA failed: ") + core::status_text(st);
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
      f.error = method + " failed: " + fit.error;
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
  if (method == "rls") return 0x12f;  // dx0 dx1 dx2 k00 k11 k22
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
