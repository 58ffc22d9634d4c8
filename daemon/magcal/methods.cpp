#include "methods.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/status.hpp"
#include "ahrs/estimators/estimators.hpp"

namespace ahrs::magcal {
namespace {

constexpr Method kMethods[] = {
    {"ga", "the paper's genetic algorithm (firmware/core), bit-identical to the board's", fit_ga},
    {"rls", "the paper's RLS on its 6-coefficient linearised model (no misalignment)",
     [](const MethodInput& in) { return from_estimator(est::fit_rls(in.normalised, {})); }},
    {"lm", "Levenberg-Marquardt over all nine parameters, the reference optimum",
     [](const MethodInput& in) { return from_estimator(est::fit_lm(in.normalised, {})); }},
};

constexpr const char* kGeneNames[core::kGeneCount] = {"dx0", "dx1", "dx2", "k00", "k10",
                                                      "k11", "k20", "k21", "k22"};

std::string status_reason(core::Status st) {
  return std::string(hostcal::status_name(st)) + ": " + core::status_text(st);
}

}  // namespace

std::span<const Method> methods() { return kMethods; }

const Method* find_method(std::string_view name) {
  for (const Method& m : kMethods)
    if (m.name == name) return &m;
  return nullptr;
}

std::string method_names() {
  std::string names;
  for (const Method& m : kMethods) names += (names.empty() ? "" : ", ") + std::string(m.name);
  return names;
}

MethodResult fit_ga(const MethodInput& in) {
  const FitOptions& o = in.options;
  MethodResult r;
  if (o.preset != "paper") {
    r.error = "unknown GA preset '" + o.preset + "' (known: paper)";
    return r;
  }
  core::GaSettings s = core::preset_paper();
  s.seed = o.seed;
  if (o.generations) s.generations = *o.generations;
  if (o.population) s.population = *o.population;
  if (o.subset) s.subset = *o.subset;
  if (o.tolerance) s.tolerance = *o.tolerance;
  s.bounds.gain = o.gain_bound;
  if (o.misalignment_bound) s.bounds.misalignment = *o.misalignment_bound;
  if (o.bias_bound) s.bounds.bias = *o.bias_bound;
  // A dataset smaller than the subset is evaluated whole every generation.
  if (s.subset > in.data.count) s.subset = in.data.count;
  if (const core::Status st = core::validate(s); st != core::Status::ok) {
    r.error = "invalid GA settings (population 4.." + std::to_string(core::kMaxPopulation) +
              ", subset 9.." + std::to_string(core::kMaxSubset) + ")";
    return r;
  }
  // GaRun holds the population and the subset's features: about 20 KB, kept off the stack.
  auto run = std::make_unique<core::GaRun>();
  core::Status st = run->start(in.data, in.norm, s);
  if (st == core::Status::ok) {
    run->step(s.generations);
    core::GaResult result{};
    st = run->finish(result);
    for (int j = 0; j < core::kGeneCount; ++j) r.genes[j] = result.genes.s[j];
    r.generations = result.generations;
  }
  if (st != core::Status::ok) {
    r.error = status_reason(st);
    return r;
  }
  // A gene held at its bound means the search range was too small for this sensor: say so.
  const float bound[core::kGeneCount] = {s.bounds.bias, s.bounds.bias, s.bounds.bias,
                                         s.bounds.gain, s.bounds.misalignment, s.bounds.gain,
                                         s.bounds.misalignment, s.bounds.misalignment,
                                         s.bounds.gain};
  nlohmann::json at_bound = nlohmann::json::array();
  for (int j = 0; j < core::kGeneCount; ++j)
    if (std::fabs(static_cast<float>(r.genes[j])) >= bound[j]) at_bound.push_back(kGeneNames[j]);
  r.extra = {{"preset", o.preset},
             {"population", s.population},
             {"subset", s.subset},
             {"elite", s.elite},
             {"selection", "roulette"},
             {"final_step", core::mutation_step(s.h0, core::decay_constant(s), s.generations)},
             {"bounds", {{"bias", s.bounds.bias}, {"gain", s.bounds.gain},
                         {"misalignment", s.bounds.misalignment}}},
             {"genes_at_bound", at_bound}};
  return r;
}

hostcal::FitReport run_method(const Method& m, const MethodInput& in,
                              const hostcal::DatasetInfo& info, const std::string& source) {
  const std::string where = source + ": method " + std::string(m.name) + ": ";
  const auto t0 = std::chrono::steady_clock::now();
  MethodResult res = m.run(in);
  const auto t1 = std::chrono::steady_clock::now();
  if (!res.error.empty()) throw CalibrationFailed(where + res.error);
  core::Genes g{};
  for (int j = 0; j < core::kGeneCount; ++j) {
    if (!std::isfinite(res.genes[j]) || std::fabs(res.genes[j]) > 3.0e38)
      throw CalibrationFailed(where + status_reason(core::Status::not_finite));
    g.s[j] = static_cast<float>(res.genes[j]);
  }
  // The same guards as the board's, whatever the method.
  if (const core::Status st = core::check_solution(g, in.data, in.norm); st != core::Status::ok)
    throw CalibrationFailed(where + status_reason(st));
  hostcal::FitReport rep;
  rep.method = std::string(m.name);
  rep.genes = res.genes;
  rep.norm = in.norm;
  rep.field_given = in.options.field.has_value();
  rep.unit = info.mag_unit;
  rep.fitness = core::dataset_fitness(g, in.data, in.norm);
  rep.samples = in.data.count;
  rep.input_samples = info.source_count;
  rep.generations = res.generations;
  rep.seed = in.options.seed;
  rep.elapsed_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  rep.extra = std::move(res.extra);
  return rep;
}

}  // namespace ahrs::magcal
