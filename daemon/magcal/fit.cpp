// magcal fit: CSV in, one JSON result out.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/error.hpp"
#include "ahrs/hostcal/atomic_file.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/result.hpp"
#include "commands.hpp"
#include "location.hpp"
#include "quality_report.hpp"

namespace ahrs::magcal {

namespace {

// add_fit's footer: the input, the output, the accelerometer term, the model and the exit codes.
constexpr const char* kFitFooter =
    "Reads CSV whose header (the first line naming mx, my, mz; earlier lines are skipped) "
    "names the magnetometer columns; '-' reads standard input. Prints one JSON object: the "
    "correction corrected = D - K*D - bias in input units, the genes in normalised units, "
    "the normalisation and the fitness. Recordings longer than 4096 samples are subsampled "
    "evenly (samples floor(k*n/4096)); values that are not integer counts are quantised to "
    "int16 with unit max|value|/30000.\n"
    "With columns ax, ay, az the accelerometer term (the constancy of the dip) is added to "
    "the fitness of ga and lm (--accel-weight, --no-accel); samples whose |a| is not within "
    "1 g +- --accel-tolerance are left out of it. With the term, lm also corrects the bias "
    "that magnetometer noise gives the fit on a vehicle that cannot tumble (--lm-noise, "
    "--plain-lm). --model yaw fits dx0, dx1, k00, k10, k11 "
    "only (a vehicle that can only yaw); auto picks full or yaw from the coverage. Genes not "
    "fitted are listed under \"fixed\" and reported as null, never as calibrated values. "
    "Every result passes the core's quality gates (coverage, gains, misalignment, residual, "
    "dip spread, and with --radius-range the field radius) or nothing is written.\n"
    "Exit codes: 0 success, 1 bad input, 2 usage, 3 calibration failed (mirror or degenerate "
    "solution, or an lm descent that did not converge), 4 refused by a quality gate.";

// The method and the GA's settings.
void add_method_options(CLI::App* c, FitOptions& o) {
  c->add_option("--method", o.method, "calibration method: " + method_names())
      ->capture_default_str();
  c->add_option("--preset", o.preset, "GA settings preset: paper (Table 1)")
      ->check(CLI::IsMember({"paper"}))
      ->capture_default_str();
  c->add_option("--seed", o.seed, "GA seed")->capture_default_str();
  c->add_option("--generations", o.generations, "GA generations (paper: 7500)")
      ->check(CLI::Range(1u, 10000000u));
  c->add_option("--population", o.population, "GA population (paper: 32)")
      ->check(CLI::Range(4u, 64u));
  c->add_option("--subset", o.subset,
                "samples per generation (paper: 64; at most the dataset's size)")
      ->check(CLI::Range(9u, 256u));
  c->add_option("--tolerance", o.tolerance,
                "GA final mutation step t (paper: 0.018); the step decays from h0 = 0.1 to it")
      ->check(CLI::Range(0.0001f, 0.099f));
  c->add_option("--gain-bound", o.gain_bound,
                "GA bound on |k_ii|, below 1 so I - K keeps a positive diagonal")
      ->check(CLI::Range(0.01f, 0.99f))
      ->capture_default_str();
  c->add_option("--misalignment-bound", o.misalignment_bound, "GA bound on |k_ij|, i > j")
      ->check(CLI::Range(0.01f, 1.0f));
  c->add_option("--bias-bound", o.bias_bound, "GA bound on |bias|, normalised units")
      ->check(CLI::Range(0.01f, 100.0f));
}

// The accelerometer term, the lm noise correction and the model fitted.
void add_accel_options(CLI::App* c, FitOptions& o) {
  c->add_option("--accel-weight", o.accel_weight,
                "weight of the accelerometer term (used when the CSV has ax, ay, az)")
      ->check(CLI::Range(0.0f, 10000.0f))
      ->capture_default_str();
  c->add_flag("--no-accel", o.no_accel, "fit on the magnetometer alone even with ax, ay, az");
  c->add_option("--accel-tolerance", o.accel_tolerance,
                "|a| must be within 1 g +- this (g) for a sample to enter the accelerometer term")
      ->check(CLI::Range(0.001f, 1.0f))
      ->capture_default_str();
  CLI::Option* lm_noise = c->add_option("--lm-noise", o.lm_noise,
                "lm with the accelerometer term: correct the noise's bias of the fit by "
                "weighting each residual by its noise (weighted, needs no sigma), by "
                "subtracting the expected noise with sigma from the residual (aware), or not "
                "(off); the JSON says which ran (lm_noise) and the sigma (noise_sigma)")
      ->check(CLI::IsMember({"weighted", "aware", "off"}))
      ->capture_default_str();
  c->add_flag_callback(
      "--plain-lm", [&o] { o.lm_noise = "off"; },
      "lm minimises the GA's own fitness, without the noise correction (--lm-noise off)")
      ->excludes(lm_noise);
  c->add_option("--model", o.model,
                "parameters fitted: full (all nine), yaw (dx0, dx1, k00, k10, k11), auto (from "
                "the coverage)")
      ->check(CLI::IsMember({"full", "yaw", "auto"}))
      ->capture_default_str();
}

// --radius-range's MIN,MAX. One token, parsed here: as a pair, CLI11 took the next argument
// (the CSV file) as MAX when the comma was missing, and its error named neither.
std::pair<float, float> radius_range_of(const std::string& text) {
  const auto bad = [&text](const std::string& why) {
    return CLI::ValidationError("--radius-range", "'" + text + "': " + why);
  };
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    throw bad("expected MIN,MAX, e.g. 15,100");
  float v[2] = {0.0f, 0.0f};
  std::string part[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int k = 0; k < 2; ++k) {
    std::string& p = part[k];
    p.erase(0, p.find_first_not_of(' '));  // "15, 100" as typed
    p.erase(p.find_last_not_of(' ') + 1);
    const char* end = p.data() + p.size();
    const auto r = std::from_chars(p.data(), end, v[k]);
    const std::string what = std::string(k == 0 ? "MIN" : "MAX") + " '" + p + "'";
    if (r.ec == std::errc::result_out_of_range) throw bad(what + " is out of range");
    if (p.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v[k]))
      throw bad(what + " is not a number");
  }
  if (!(v[0] >= 0.0f && v[0] < v[1])) throw bad("MIN must be >= 0 and below MAX");
  return {v[0], v[1]};
}

// The quality gates' limits.
void add_gate_options(CLI::App* c, FitOptions& o) {
  c->add_option_function<std::string>(
      "--radius-range", [&o](const std::string& text) { o.radius_range = radius_range_of(text); },
      "field-radius gate MIN,MAX in input units (e.g. 15,100 for uT); off by default");
  c->add_option("--residual-max", o.residual_max,
                "residual gate: rms of 1 - |X| at most this, or at most 1.5 times the noise "
                "of consecutive samples (up to 0.15), normalised units")
      ->check(CLI::Range(0.0001f, 1.0f))
      ->capture_default_str();
  c->add_option("--dip-spread-max", o.dip_spread_max_deg,
                "dip-spread gate: standard deviation of the dip at most this, or at most 1.5 "
                "times its noise of consecutive samples (up to 6), degrees")
      ->check(CLI::Range(0.01f, 90.0f))
      ->capture_default_str();
  c->add_option("--noise-factor", o.noise_factor,
                "residual and dip-spread gates: pass up to this many times the noise of "
                "consecutive samples (0: the fixed limits alone)")
      ->check(CLI::Range(0.0f, 10.0f))
      ->capture_default_str();
}

}  // namespace

CLI::App* add_fit(CLI::App& app, FitOptions& o) {
  CLI::App* c = app.add_subcommand("fit", "Calibrate a CSV recording; print one JSON result");
  c->footer(kFitFooter);
  add_method_options(c, o);
  c->add_option("--field", o.field,
                "field strength in input units for the normalisation scale (default: sphere fit)")
      ->check(CLI::PositiveNumber);
  add_accel_options(c, o);
  add_gate_options(c, o);
  c->add_option("--out", o.out, "write the JSON result here (atomically) instead of stdout");
  add_location_options(c, o);
  add_export_options(c, o.exporting);
  c->add_option("FILE", o.file, "CSV recording, or - for standard input")->required();
  return c;
}

namespace {

// Per sample the core's gravity direction (fitness.hpp) in double for lm; empty without the
// accelerometer term.
std::vector<hostcal::Vec3d> gravity_of(const hostcal::Recording& rec, const core::Dataset& data,
                                       const FitOptions& o, bool accel) {
  std::vector<hostcal::Vec3d> gravity;
  if (!accel) return gravity;
  std::vector<core::Vec3f> g(data.count);
  if (core::dataset_gravity(data, o.accel_tolerance, g.data()) == 0)
    throw Error(Fault::input, hostcal::sample_lines(rec) +
                                  fmt::format(": no sample has an accelerometer reading within "
                                              "1 g +- {:g} g (columns ax, ay, az must be in g); "
                                              "use --no-accel",
                                              o.accel_tolerance));
  for (const core::Vec3f& v : g) gravity.push_back({v.x, v.y, v.z});
  return gravity;
}

// --model auto: the genes the coverage determines (with the accelerometer term of `weight`).
uint16_t auto_mask(const core::Dataset& data, const core::Normalisation& norm,
                   const FitOptions& o, float weight) {
  const core::GateLimits l = gate_limits(o);
  const uint16_t mask = core::choose_gene_mask(data, norm, l, weight, o.accel_tolerance);
  // choose_gene_mask falls back to all nine when nothing is determined. The reduced model is
  // fitted without the term (below), so when the full one is not determined with the term,
  // judge the reduced one without it.
  if (mask != core::kAllGenes || !(weight > 0.0f)) return mask;
  const core::Determination d = core::determination(
      core::Genes{}, data, norm, core::kAllGenes, l.determination_max, weight, o.accel_tolerance);
  const bool full_ok = d.determined == core::kAllGenes &&
                       core::coverage_share(core::dataset_cells(data, norm)) >=
                           l.coverage_min_full;
  if (!full_ok && core::choose_gene_mask(data, norm, l, 0.0f, o.accel_tolerance) ==
                      core::kYawGenes)
    return core::kYawGenes;
  return mask;
}

uint16_t model_mask(const core::Dataset& data, const core::Normalisation& norm,
                    const FitOptions& o, float weight) {
  if (o.model == "yaw") return core::kYawGenes;
  if (o.model == "auto") return auto_mask(data, norm, o, weight);
  return core::kAllGenes;
}

// The fit of the model chosen, and when --model auto chose the full one and it turned out not
// determined, of the reduced one instead.
struct ModelFit {
  hostcal::FitReport report;
  uint16_t mask = core::kAllGenes;
  std::string not_full;  // why the full model was given up, or empty
};

template <class FitModel>
ModelFit fit_with_fallback(const FitOptions& o, uint16_t mask, const FitModel& fit_model) {
  // The coverage estimate before the fit (at the identity, with the accelerometer term's heavy
  // weight) can pass a full model that the data do not determine: the solution's own coverage
  // then refuses it, or the fit runs off along an undetermined direction (a degenerate or
  // mirrored solution, a descent that does not converge). Either way the full model is not
  // determined, and auto fits the reduced one, saying why.
  ModelFit out;
  out.mask = mask;
  const bool may_reduce = o.model == "auto" && mask == core::kAllGenes;
  try {
    out.report = fit_model(mask);
  } catch (const Error& e) {
    const bool undetermined =
        e.fault() == Fault::failed ||
        (e.fault() == Fault::refused && e.code() == core::gate_name(core::Gate::coverage));
    if (!may_reduce || !undetermined) throw;
    out.not_full = e.what();
  }
  if (!out.not_full.empty()) {
    out.mask = core::kYawGenes;
    out.report = fit_model(out.mask);
  }
  return out;
}

// Why the model is what it is, and what became of the accelerometer term and the input unit.
void explain_model(hostcal::FitReport& rep, const ModelFit& f, const FitOptions& o, bool accel,
                   const hostcal::Recording& rec) {
  const bool reduced = f.mask != core::kAllGenes;
  if (o.model == "auto")
    rep.extra["model_choice"] =
        f.not_full.empty()
            ? std::string(reduced ? "yaw: the coverage determines only it"
                                  : "full: the coverage determines all nine genes")
            : "yaw: the full model is not determined by these data (" + f.not_full + ")";
  if (accel && reduced)
    rep.extra["accel_term"] = "not used: the reduced model fixes the vertical genes the dip needs";
  if (!rec.mag_unit.empty()) rep.extra["input_unit"] = rec.mag_unit;  // from the preamble
}

void write_output(const FitOptions& o, const std::string& text) {
  if (!o.out.empty()) {
    hostcal::write_file_atomic(o.out, text);
  } else {
    std::cout << text << std::flush;
    if (!std::cout) throw Error(Fault::io, "<stdout>: cannot write");
  }
}

}  // namespace

void run_fit(const FitOptions& o) {
  const Method* method = find_method(o.method);
  if (method == nullptr)
    throw Error(Fault::usage,
                "fit: unknown method '" + o.method + "' (known: " + method_names() + ")");
  const std::optional<LocationField> place = location_field(o);
  const hostcal::Recording rec = hostcal::read_csv(o.file);
  // 48 KB: on the heap, not the stack.
  auto data = std::make_unique<core::Dataset>();
  const hostcal::DatasetInfo info = hostcal::to_dataset(rec, *data);
  const core::Normalisation norm = hostcal::normalise(*data, info, o.field, rec);
  const std::vector<hostcal::Vec3d> normalised = hostcal::normalised_samples(*data, norm);
  const bool accel = rec.has_acc && !o.no_accel && o.accel_weight > 0.0f;
  const std::vector<hostcal::Vec3d> gravity = gravity_of(rec, *data, o, accel);
  const float weight = accel ? o.accel_weight : 0.0f;
  // With the vertical genes fixed the dip cannot be made constant (the sphere fit's vertical
  // scale is arbitrary on level data), so the term fights the magnitude: bench/limited_rotation
  // measured 0.21° heading RMS for lm-reduced without it and 0.35° with it. Not used there.
  auto fit_model = [&](uint16_t m) {
    const bool red = m != core::kAllGenes;
    const MethodInput in{*data, norm, normalised, o, m, red ? 0.0f : weight,
                         red ? std::span<const hostcal::Vec3d>{} : std::span(gravity)};
    return run_method(*method, in, info, rec.source);
  };
  const ModelFit f = fit_with_fallback(o, model_mask(*data, norm, o, weight), fit_model);
  const uint16_t mask = f.mask;
  hostcal::FitReport rep = f.report;
  explain_model(rep, f, o, accel, rec);
  // A yaw-only vehicle at a known place: the vertical axis from the dip (location.hpp).
  const uint16_t calibrated =
      place && mask != core::kAllGenes ? fit_vertical(*place, normalised, gravity, rep, mask)
                                       : mask;
  nlohmann::ordered_json result = hostcal::fit_result_json(rep);
  null_uncalibrated(result, calibrated);
  if (place) result["location"] = check_location(*place, o, rep, *data, mask);
  write_output(o, fit_output(o.exporting, result, o.file));
}

}  // namespace ahrs::magcal
