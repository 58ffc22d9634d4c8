#include "methods.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/status.hpp"
#include "ahrs/estimators/estimators.hpp"
#include "quality_report.hpp"

namespace ahrs::magcal {
namespace {

MethodResult method_rls(const MethodInput& in);
MethodResult method_lm(const MethodInput& in);

constexpr Method kMethods[] = {
    {"ga", "the paper's genetic algorithm (firmware/core), bit-identical to the board's", fit_ga},
    {"rls", "the paper's RLS on its 6-coefficient linearised model (no misalignment)", method_rls},
    {"lm", "Levenberg-Marquardt, the reference optimum of the same fitness as the GA", method_lm},
};


std::string status_reason(core::Status st) {
  return std::string(core::status_name(st)) + ": " + core::status_text(st);
}

MethodResult method_rls(const MethodInput& in) {
  if (in.gene_mask != core::kAllGenes) {
    MethodResult r;
    r.error = Error(Fault::usage,
                    "rls fits only its own 6-coefficient model; use --method lm or ga "
                    "for a reduced model");
    return r;
  }
  // The linearised model has no accelerometer term; the report says it was not used.
  MethodResult r = from_estimator(est::fit_rls(in.normalised, {}));
  r.extra["accel_term_used"] = false;
  return r;
}

MethodResult method_lm(const MethodInput& in) {
  est::LmOptions o;
  o.gene_mask = in.gene_mask;
  std::string variant = "off";
  if (in.dip_weight > 0.0f) {
    o.gravity = in.gravity;
    o.dip_weight = in.dip_weight;
    variant = in.options.lm_noise;
    o.noise_weighted = variant == "weighted";
    o.noise_aware = variant == "aware";
  }
  MethodResult r = from_estimator(est::fit_lm(in.normalised, o));
  r.extra["lm_noise"] = variant;  // noise_sigma (normalised units) comes from fit_lm when on
  // fit_lm's message says which descent did not converge; add what the user can do about it.
  if (r.why().find("did not converge") != std::string::npos)
    r.error = Error(
        r.error->fault(),
        r.why() + (variant == "off"
                       ? "; the data may not determine all nine genes (--model auto or yaw)"
                       : "; the data may not determine all nine genes (--model auto or yaw), or "
                         "--plain-lm fits without the noise correction"));
  return r;
}

// The core GA's gene mask (GaSettings::gene_mask) is the lead's change in progress: detected,
// so that magcal builds before and after it and refuses a reduced GA model until it is there.
template <class S>
constexpr bool kGaHasGeneMask = requires(S s) { s.gene_mask; };

template <class S>
bool set_gene_mask(S& s, uint16_t mask) {
  if constexpr (kGaHasGeneMask<S>) {
    s.gene_mask = mask;
    return true;
  } else {
    return mask == core::kAllGenes;
  }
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
    r.error = Error(Fault::usage, "unknown GA preset '" + o.preset + "' (known: paper)");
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
  s.dip_weight = in.dip_weight;
  s.noise_weighted = true;  // the term's noise-weighted form, as the board's GA alone
  s.accel_tolerance = o.accel_tolerance;
  if (!set_gene_mask(s, in.gene_mask)) {
    r.error =
        Error(Fault::failed,
              "this build's GA has no reduced model (GaSettings::gene_mask); use --method lm");
    return r;
  }
  // A dataset smaller than the subset is evaluated whole every generation.
  if (s.subset > in.data.count) s.subset = in.data.count;
  if (const core::Status st = core::validate(s); st != core::Status::ok) {
    r.error = Error(Fault::usage, "invalid GA settings (population 4.." +
                                      std::to_string(core::kMaxPopulation) + ", subset 9.." +
                                      std::to_string(core::kMaxSubset) + ")");
    return r;
  }
  // GaRun holds the population, the subset and the draw tables: about 15 KB, kept off the stack.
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
    r.error = Error(Fault::failed, status_reason(st));
    return r;
  }
  // A gene held at its bound means the search range was too small for this sensor: say so.
  const float bound[core::kGeneCount] = {s.bounds.bias, s.bounds.bias, s.bounds.bias,
                                         s.bounds.gain, s.bounds.misalignment, s.bounds.gain,
                                         s.bounds.misalignment, s.bounds.misalignment,
                                         s.bounds.gain};
  nlohmann::json at_bound = nlohmann::json::array();
  for (int j = 0; j < core::kGeneCount; ++j)
    if (std::fabs(static_cast<float>(r.genes[j])) >= bound[j]) at_bound.push_back(core::kGeneNames[j]);
  r.extra = {{"preset", o.preset},
             {"population", s.population},
             {"subset", s.subset},
             {"elite", s.elite},
             {"selection", "roulette"},
             {"final_step", core::mutation_step(s.h0, core::decay_constant(s), s.generations)},
             {"bounds", {{"bias", s.bounds.bias}, {"gain", s.bounds.gain},
                         {"misalignment", s.bounds.misalignment}}},
             {"genes_at_bound", at_bound},
             {"dip_weight", s.dip_weight}};
  return r;
}

hostcal::FitReport run_method(const Method& m, const MethodInput& in,
                              const hostcal::DatasetInfo& info, const std::string& source) {
  const std::string where = source + ": method " + std::string(m.name) + ": ";
  const auto t0 = std::chrono::steady_clock::now();
  MethodResult res = m.run(in);
  const auto t1 = std::chrono::steady_clock::now();
  // Every method's failure is a failed calibration (exit 3), whatever its cause.
  if (res.error) throw Error(Fault::failed, where + res.why());
  core::Genes g{};
  for (int j = 0; j < core::kGeneCount; ++j) {
    if (!std::isfinite(res.genes[j]) || std::fabs(res.genes[j]) > 3.0e38)
      throw Error(Fault::failed, where + status_reason(core::Status::not_finite));
    g.s[j] = static_cast<float>(res.genes[j]);
  }
  // The same guards as the board's, whatever the method.
  if (const core::Status st = core::check_solution(g, in.data, in.norm); st != core::Status::ok)
    throw Error(Fault::failed, where + status_reason(st));
  hostcal::FitReport rep;
  rep.method = std::string(m.name);
  rep.genes = res.genes;
  rep.norm = in.norm;
  rep.field_given = in.options.field.has_value();
  rep.unit = info.mag_unit;
  // Genes outside the model must come back as exactly 0 from every method.
  for (int j = 0; j < core::kGeneCount; ++j)
    if (!(in.gene_mask & (1u << j)) && res.genes[j] != 0.0)
      throw Error(Fault::failed,
                  where + "gene " + std::to_string(j) + " is outside the model fitted but not 0");
  const bool accel = in.dip_weight > 0.0f;
  const core::GateLimits limits = gate_limits(in.options);
  const core::GateVerdict verdict =
      core::check_gates(g, in.gene_mask, in.data, in.norm, limits, in.dip_weight,
                        in.options.accel_tolerance);
  if (!verdict.ok)
    throw Error(Fault::refused, where + gate_message(verdict, limits),
                core::gate_name(verdict.first));
  rep.fitness = core::dataset_fitness(g, in.data, in.norm, in.dip_weight,
                                      accel ? in.options.accel_tolerance : 0.0f);
  rep.samples = in.data.count;
  rep.input_samples = info.source_count;
  rep.generations = res.generations;
  rep.seed = in.options.seed;
  rep.elapsed_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  rep.extra = std::move(res.extra);
  rep.extra["model"] = model_name(in.gene_mask);
  rep.extra["fitted"] = gene_names(in.gene_mask, true);
  rep.extra["fixed"] = gene_names(in.gene_mask, false);
  rep.extra["quality"] = quality_json(verdict);
  rep.extra["accel_term"] =
      accel ? nlohmann::json{{"weight", in.dip_weight},
                             {"tolerance_g", in.options.accel_tolerance},
                             {"samples", rep.fitness.dip_count},
                             {"dip_mean", rep.fitness.dip_mean},
                             {"dip_spread", rep.fitness.dip_spread},
                             {"total", rep.fitness.total}}
            : nlohmann::json(nullptr);
  return rep;
}

}  // namespace ahrs::magcal
