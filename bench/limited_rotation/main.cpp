// limited_rotation: heading error of every calibration method on a vehicle that yaws freely but
// pitches and rolls only within an envelope (bench/README.md, the vehicle that cannot tumble).
// For each envelope and seed: the vehicle
// simulator's 4096 samples (inclination 70°, the paper's distortion and noise, an accelerometer;
// firmware/sim vehicle_sim.hpp) through magcal's path (scenario.hpp), then
//   ga          the paper's GA and fitness (daemon/fastga: bit-identical to the board's, faster)
//   ga+accel    the same GA with the accelerometer term, weight λ (GaSettings::dip_weight), in
//               its noise-weighted form as the board's GA alone runs it (ga+accel+plain, named
//               in --methods: the plain form; ga+accel+nw+lm: the weighted GA before the
//               refinement)
//   ga+lm, ga+accel+lm  the default on-device method: the GA with core::kOnboardGenerations,
//               then the board's refinement (core/refine.hpp; with the accelerometer term it
//               minimises the noise-weighted form), as the board runs it
//   rls         the paper's RLS (6 coefficients)
//   lm          Levenberg-Marquardt, magnitude term only
//   lm+accel    Levenberg-Marquardt with the same accelerometer term as the GA
// and for the yaw-only manoeuvre the reduced model {Δx0, Δx1, k00, k10, k11} (the rest fixed
// at 0), magnitude only and with the accelerometer term: lm-reduced(+accel), ga-reduced(+accel).
// (With the vertical genes fixed the dip cannot be made constant on the sphere fit's
// normalisation, so the term may hurt there.) With the inclination known (the World Magnetic
// Model's at the place) the vertical axis follows from the dip: lm-reduced+vert on the host
// (est::fit_yaw_vertical), and as the board does it, its float32 core::fit_vertical after the
// paper's GA (ga-reduced+vert) or after the default on-device method (ga+lm-reduced+vert).
// The metric is the tilt-compensated heading against the truth over headings within the
// envelope (scenario.hpp); a failed fit (the method's own guards) is counted, not averaged.
// Prints one table: per envelope and method the fits that succeeded, heading RMS mean and worst
// over the seeds, the worst maximum error, and the field-magnitude residual. Exit 0 when it ran,
// 1 when a --max-rms bound is not met (a method over its bound, failed on a seed, or a bound
// naming no row of the table), 2 on bad options.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/ga.hpp"
#include "ahrs/core/refine.hpp"
#include "ahrs/core/vertical.hpp"
#include "ahrs/error.hpp"
#include "ahrs/estimators/yaw_vertical.hpp"
#include "ahrs/fastga/fastga.hpp"
#include "options.hpp"
#include "scenario.hpp"

namespace {

using ahrs::bench::Options;
using ahrs::est::Genes9;
using namespace ahrs;
namespace proto = ahrs::protocol;


// The yaw-only manoeuvre: level with a wobble of at most this much in pitch and roll (a real
// hull is never exactly level, and an exactly planar dataset has no sphere fit at all).
constexpr double kYawWobbleDeg = 2.0;
// A yaw-only calibration is also scored at pitch and roll up to this (a hull in a seaway): the
// vertical axis, which level data leave uncalibrated, enters the heading there.
constexpr double kYawScoreTiltDeg = 3.0;
constexpr double kRad = 3.14159265358979323846 / 180.0;

struct Outcome {
  bool ok = false;
  std::string error;
  Genes9 genes{};
  std::optional<Genes9> std_error{};  // lm: from σ²(JᵀJ)⁻¹ (fixed genes 0)
};

// The settings the board runs for a cal_start of the paper's preset (app::ga_settings_of): with
// refine > 0 the default on-device method (the GA on the plain accelerometer term, its elite
// scored at the end, then the refinement), else the GA alone (on the term's weighted form).
core::GaSettings board_settings(uint64_t seed, float lambda, uint16_t mask, uint32_t generations,
                                uint32_t refine) {
  proto::CalStart m;
  // The preset as the host sends it: the message's own default gain bound (0.5) is not the
  // preset's (0.9); its other GA fields' defaults are.
  m.bound_gain = core::preset_paper().bounds.gain;
  m.method = refine > 0 ? proto::CalMethod::on_device_ga_lm : proto::CalMethod::on_device_ga;
  m.refine_iterations = static_cast<uint16_t>(refine);
  m.seed = seed;
  m.generations = generations;
  m.gene_mask = mask;
  m.use_accelerometer = lambda > 0.0f;
  m.accel_weight = lambda;
  return app::ga_settings_of(m);
}

// The board's GA (then refinement with refine > 0). noise_weighted, when given, overrides the
// board's choice of the accelerometer term's form: the on-demand rows the board cannot run,
// ga+accel+plain and ga+accel+nw+lm.
Outcome run_ga(const bench::Scenario& sc, uint64_t seed, float lambda, uint16_t mask,
               uint32_t generations, uint32_t refine = 0,
               std::optional<bool> noise_weighted = std::nullopt) {
  core::GaSettings s = board_settings(seed, lambda, mask, generations, refine);
  if (noise_weighted) s.noise_weighted = *noise_weighted;
  core::GaResult r{};
  Outcome o;
  core::Status st = fastga::run_ga(*sc.data, sc.norm, s, r);
  core::RefineResult refined{};
  if (refine > 0) st = core::refine_ga_result(*sc.data, s, refine, st, r, refined);
  if (st != core::Status::ok) {
    o.error = core::status_text(st);
    return o;
  }
  o.ok = true;
  for (int j = 0; j < 9; ++j) o.genes[j] = r.genes.s[j];
  return o;
}

// The board's vertical fit (core/vertical.hpp, float32, the code the board runs) after a
// reduced-model GA: the inclination known, as the host sends it with the calibration request.
Outcome with_vertical(const bench::Scenario& sc, Outcome o) {
  if (!o.ok) return o;
  core::Genes g{};
  for (int j = 0; j < 9; ++j) g.s[j] = static_cast<float>(o.genes[j]);  // the GA's floats
  core::VerticalSettings vs;
  vs.sin_inclination = static_cast<float>(std::sin(sc.settings.inclination_deg * kRad));
  vs.accel_tolerance = bench::kAccelTolerance;
  core::VerticalResult v;
  const core::Status st = core::fit_vertical(*sc.data, sc.norm, g, vs, v);
  if (st != core::Status::ok) return Outcome{false, core::status_text(st), {}, std::nullopt};
  for (int j = 0; j < 9; ++j) o.genes[j] = v.genes.s[j];
  return o;
}

Outcome from_fit(const est::Fit& f) {
  Outcome o{f.ok(), f.why(), f.genes, std::nullopt};
  if (f.ok() && f.extra.contains("std_error")) {
    Genes9 se{};
    for (std::size_t i = 0; i < 9; ++i) {
      const auto& v = f.extra["std_error"][i];
      se[i] = v.is_null() ? 0.0 : v.get<double>();
    }
    o.std_error = se;
  }
  return o;
}

// Noise-aware lm (LmOptions::noise_aware): which terms are corrected, and σ estimated from the
// fit (as the product does) or, for comparison only, the simulator's true σ.
struct NoiseAware {
  bool on = false, magnitude = true, dip = true, true_sigma = false;
  double sigma_scale = 1.0;  // with true_sigma
  bool weighted = false;     // the σ-free noise-weighted fit instead (LmOptions::noise_weighted)
};

Outcome run_lm(const bench::Scenario& sc, double lambda, uint16_t mask, NoiseAware na = {}) {
  est::LmOptions o;
  o.gene_mask = mask;
  o.noise_aware = na.on && !na.weighted;
  o.noise_weighted = na.weighted;
  o.correct_magnitude = na.magnitude;
  o.correct_dip = na.dip;
  if (na.true_sigma)
    o.noise_sigma =
        na.sigma_scale * sc.settings.noise_sigma / (sc.info.mag_unit * sc.norm.scale);
  if (lambda > 0) {
    o.gravity = sc.gravity;
    o.dip_weight = lambda;
  }
  return from_fit(est::fit_lm(sc.normalised, o));
}

struct Row {
  int ok = 0, runs = 0;
  double rms_sum = 0, rms_worst = 0, max_worst = 0, field_rms_sum = 0, level_sum = 0;
  double tilt_sum = 0, tilt_worst = 0;  // yaw-only: at ±kYawScoreTiltDeg
  std::string first_error;
  // --gene-stats: per successful fit, its scenario (index into the kept ones), genes - truth,
  // and the method's own standard errors when it reports them.
  std::vector<std::size_t> scenario;
  std::vector<Genes9> error;
  std::vector<Genes9> std_error;
};

// --max-rms: the bounds of one envelope's rows; adds a line per violation and marks each bound
// that named a row, so that a misspelt bound is itself a failure.
void check_bounds(const std::vector<std::string>& bounds, const std::string& envelope,
                  const std::map<std::string, Row>& rows, std::vector<bool>& matched,
                  std::vector<std::string>& violations) {
  for (size_t i = 0; i < bounds.size(); ++i) {
    const std::string& b = bounds[i];
    const size_t slash = b.find('/'), eq = b.find('=');
    if (b.substr(0, slash) != envelope) continue;
    const auto it = rows.find(b.substr(slash + 1, eq - slash - 1));
    if (it == rows.end()) continue;
    matched[i] = true;
    const Row& r = it->second;
    const double bound = std::stod(b.substr(eq + 1));
    if (r.ok < r.runs)
      violations.push_back(b + ": failed on " + std::to_string(r.runs - r.ok) + " of " +
                           std::to_string(r.runs) + " seeds: " + r.first_error);
    else if (!(r.rms_sum / r.ok <= bound))
      violations.push_back(b + ": heading RMS " + std::to_string(r.rms_sum / r.ok) + "°");
  }
}

constexpr const char* kGeneNames[9] = {"Δx0", "Δx1", "Δx2", "k00", "k10",
                                       "k11", "k20", "k21", "k22"};

// Mean signed error and standard deviation of each gene over the seeds, with the method's mean
// reported standard error beside them; then the heading split. The heading error is nearly
// linear in the genes' errors δ, so over the seeds E[RMS²(δ)] = RMS²(mean δ) + E[RMS²(δ - mean δ)]:
// "bias" is the heading RMS of the truth moved by the mean error alone (averaged over the
// scenarios), "variance" the rest, sqrt(total² - bias²).
void print_gene_stats(const std::string& label, const std::string& method, const Row& r,
                      const std::vector<bench::Scenario>& kept, bool yaw) {
  const std::size_t n = r.error.size();
  if (n < 2) return;
  Genes9 mean{}, sd{}, se{};
  for (const Genes9& e : r.error)
    for (int j = 0; j < 9; ++j) mean[j] += e[j] / static_cast<double>(n);
  for (const Genes9& e : r.error)
    for (int j = 0; j < 9; ++j) sd[j] += (e[j] - mean[j]) * (e[j] - mean[j]);
  for (double& v : sd) v = std::sqrt(v / static_cast<double>(n - 1));
  for (const Genes9& e : r.std_error)
    for (int j = 0; j < 9; ++j) se[j] += e[j] / static_cast<double>(r.std_error.size());
  std::printf("%s %-16s gene     mean err    sd(seeds)   t=mean/(sd/√n)  lm std_error\n",
              label.c_str(), method.c_str());
  for (int j = 0; j < 9; ++j) {
    std::printf("%s %-16s %-5s %+11.2e %11.2e %12.1f", label.c_str(), "", kGeneNames[j],
                mean[j], sd[j], sd[j] > 0 ? mean[j] / (sd[j] / std::sqrt(double(n))) : 0.0);
    if (!r.std_error.empty()) std::printf("   %11.2e", se[j]);
    std::printf("\n");
  }
  double total_sq = 0, bias_sq = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const bench::Scenario& sc = kept[r.scenario[k]];
    const Genes9 truth = bench::true_genes(sc);
    Genes9 fit = truth, shifted = truth;
    for (int j = 0; j < 9; ++j) {
      fit[j] += r.error[k][j];
      shifted[j] += mean[j];
    }
    const double t = bench::heading_error(sc, fit, yaw).rms_deg;
    const double b = bench::heading_error(sc, shifted, yaw).rms_deg;
    total_sq += t * t / static_cast<double>(n);
    bias_sq += b * b / static_cast<double>(n);
  }
  std::printf("%s %-16s heading RMS over %zu seeds: total %.3f°, bias %.3f°, variance %.3f°\n",
              label.c_str(), "", n, std::sqrt(total_sq), std::sqrt(bias_sq),
              std::sqrt(std::max(0.0, total_sq - bias_sq)));
}

double field_rms(const bench::Scenario& sc, const Genes9& g) {
  double sq = 0;
  for (const est::Vec3d& n : sc.normalised) {
    const est::Vec3d x = est::correct(g, n);
    const double r = 1.0 - std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    sq += r * r;
  }
  return std::sqrt(sq / static_cast<double>(sc.normalised.size()));
}

// An envelope's half-width in degrees (kYawWobbleDeg for "yaw"), or nullopt after saying why
// it is not one.
std::optional<double> envelope_of(const std::string& env_name) {
  if (env_name == "yaw") return kYawWobbleDeg;
  double env = 0.0;
  try {
    env = std::stod(env_name);
  } catch (const std::exception&) {
    std::fprintf(stderr, "limited_rotation: --envelopes: '%s' is not a number or 'yaw'\n",
                 env_name.c_str());
    return std::nullopt;
  }
  if (!(env > 0.0 && env <= 180.0)) {
    std::fprintf(stderr, "limited_rotation: --envelopes: %s is outside (0, 180]\n",
                 env_name.c_str());
    return std::nullopt;
  }
  return env;
}

// The table's rows for one envelope, in order, restricted to --methods when given.
std::vector<std::string> method_names(const Options& opt, bool yaw) {
  std::vector<std::string> names{"ga",       "ga+accel",    "ga+lm",       "ga+accel+lm",
                                 "rls",      "lm",          "lm+accel",    "lm+accel+nc",
                                 "lm+accel+nw"};
  // The noise-aware lm with one term corrected, or with the true σ: diagnostics, run only
  // when --methods names them.
  // The GA alone on the plain accelerometer term, and the weighted form before the refinement.
  for (const char* m : {"lm+accel+nc-mag", "lm+accel+nc-dip", "lm+accel+nc-true",
                        "ga+accel+plain", "ga+accel+nw+lm"})
    if (std::find(opt.methods.begin(), opt.methods.end(), m) != opt.methods.end())
      names.push_back(m);
  if (yaw) {
    names.push_back("ga-reduced");
    names.push_back("ga-reduced+accel");
    names.push_back("lm-reduced");
    names.push_back("lm-reduced+accel");
    // The vertical axis from the dip, the inclination known (the World Magnetic Model's): on
    // the host (lm), and on the board (its GA, refinement and float32 vertical fit).
    names.push_back("lm-reduced+vert");
    names.push_back("ga-reduced+vert");
    names.push_back("ga+lm-reduced+vert");
    // The yaw and the vertical genes fitted together on the magnitude and the dip, from the
    // vertical fit's answer (host, est::fit_yaw_joint).
    names.push_back("lm-joint+vert");
  }
  if (!opt.methods.empty())
    std::erase_if(names, [&](const std::string& m) {
      return std::find(opt.methods.begin(), opt.methods.end(), m) == opt.methods.end();
    });
  return names;
}

// lm-reduced+vert: the reduced lm, then the vertical axis from the dip (est::fit_yaw_vertical);
// with `joint` (lm-joint+vert) then the yaw and vertical genes together (est::fit_yaw_joint).
Outcome run_lm_vertical(const bench::Scenario& sc, bool joint, double joint_dip_weight) {
  Outcome o = run_lm(sc, 0.0, est::kYawGenes);
  if (!o.ok) return o;
  est::YawVerticalFit v = est::fit_yaw_vertical(sc.normalised, sc.gravity, o.genes,
                                                sc.settings.inclination_deg);
  if (joint && v.ok())
    v = est::fit_yaw_joint(sc.normalised, sc.gravity, v.genes, sc.settings.inclination_deg,
                           joint_dip_weight);
  o.ok = v.ok();
  o.error = v.why();
  o.genes = v.genes;
  return o;
}

// The GA methods of the table on one seed's scenario; nullopt for a method that is not one.
std::optional<Outcome> run_ga_method(const std::string& m, const bench::Scenario& sc, int seed,
                                     const Options& opt) {
  const float lambda = static_cast<float>(opt.lambda);
  const uint32_t gens = opt.generations, onboard = opt.onboard_generations;
  const uint32_t refine = opt.refine_iterations;
  if (m == "ga") return run_ga(sc, seed, 0.0f, est::kAllGenes, gens);
  // The board's GA alone: on the accelerometer term's weighted form.
  if (m == "ga+accel") return run_ga(sc, seed, lambda, est::kAllGenes, gens);
  if (m == "ga+lm") return run_ga(sc, seed, 0.0f, est::kAllGenes, onboard, refine);
  if (m == "ga+accel+lm") return run_ga(sc, seed, lambda, est::kAllGenes, onboard, refine);
  // Not the board's: the GA alone on the plain term, and the weighted GA before the refinement.
  if (m == "ga+accel+plain") return run_ga(sc, seed, lambda, est::kAllGenes, gens, 0, false);
  if (m == "ga+accel+nw+lm")
    return run_ga(sc, seed, lambda, est::kAllGenes, onboard, refine, true);
  if (m == "ga-reduced") return run_ga(sc, seed, 0.0f, est::kYawGenes, gens);
  if (m == "ga-reduced+accel") return run_ga(sc, seed, lambda, est::kYawGenes, gens);
  if (m == "ga-reduced+vert")
    return with_vertical(sc, run_ga(sc, seed, 0.0f, est::kYawGenes, gens));
  if (m == "ga+lm-reduced+vert")
    return with_vertical(sc, run_ga(sc, seed, 0.0f, est::kYawGenes, onboard, refine));
  return std::nullopt;
}

// The host methods of the table (rls and the lm variants) on one seed's scenario.
Outcome run_host_method(const std::string& m, const bench::Scenario& sc, const Options& opt) {
  const double lambda = opt.lambda;
  if (m == "rls") return from_fit(est::fit_rls(sc.normalised, {}));
  if (m == "lm") return run_lm(sc, 0.0, est::kAllGenes);
  if (m == "lm+accel") return run_lm(sc, lambda, est::kAllGenes);
  if (m == "lm+accel+nc") return run_lm(sc, lambda, est::kAllGenes, {true});
  if (m == "lm+accel+nw")
    return run_lm(sc, lambda, est::kAllGenes, {true, true, true, false, 1.0, true});
  if (m == "lm+accel+nc-mag") return run_lm(sc, lambda, est::kAllGenes, {true, true, false});
  if (m == "lm+accel+nc-dip") return run_lm(sc, lambda, est::kAllGenes, {true, false, true});
  if (m == "lm+accel+nc-true")
    return run_lm(sc, lambda, est::kAllGenes, {true, true, true, true, opt.nc_sigma_scale});
  if (m == "lm-reduced") return run_lm(sc, 0.0, est::kYawGenes);
  if (m == "lm-reduced+accel") return run_lm(sc, lambda, est::kYawGenes);
  if (m == "lm-reduced+vert") return run_lm_vertical(sc, false, opt.joint_dip_weight);
  if (m == "lm-joint+vert") return run_lm_vertical(sc, true, opt.joint_dip_weight);
  return Outcome{};
}

// One fit's outcome into its row: counted, and when it succeeded scored (and with --gene-stats
// its errors kept against scenario `index` of the kept ones).
void score(Row& r, const Outcome& o, const bench::Scenario& sc, bool yaw, bool gene_stats,
           std::size_t index) {
  ++r.runs;
  if (!o.ok) {
    if (r.first_error.empty()) r.first_error = o.error;
    return;
  }
  const bench::HeadingError h = bench::heading_error(sc, o.genes, yaw);
  ++r.ok;
  r.rms_sum += h.rms_deg;
  r.rms_worst = std::max(r.rms_worst, h.rms_deg);
  r.level_sum += h.level_rms_deg;
  r.max_worst = std::max(r.max_worst, h.max_deg);
  r.field_rms_sum += field_rms(sc, o.genes);
  if (yaw) {
    const double t = bench::heading_error_at_tilt(sc, o.genes, kYawScoreTiltDeg).rms_deg;
    r.tilt_sum += t;
    r.tilt_worst = std::max(r.tilt_worst, t);
  }
  if (gene_stats) {
    const Genes9 truth = bench::true_genes(sc);
    Genes9 err{};
    for (int j = 0; j < 9; ++j) err[j] = o.genes[j] - truth[j];
    r.scenario.push_back(index);
    r.error.push_back(err);
    if (o.std_error) r.std_error.push_back(*o.std_error);
  }
}

// Every method on every seed of one envelope (env: its half-width), into rows; with
// --gene-stats the scenarios into kept.
void run_envelope(const Options& opt, double env, bool yaw, const std::vector<std::string>& names,
                  std::map<std::string, Row>& rows, std::vector<bench::Scenario>& kept) {
  for (int seed = 1; seed <= opt.seeds; ++seed) {
    bench::Scenario sc;
    try {
      sim::VehicleSettings vs = sim::vehicle_preset(env, static_cast<uint64_t>(seed));
      vs.noise_sigma *= opt.noise_factor * opt.mag_noise_factor;
      vs.accel_sigma *= opt.noise_factor * opt.accel_noise_factor;
      sc = bench::make_scenario(vs);
    } catch (const ahrs::Error& e) {
      for (const std::string& m : names) {
        Row& r = rows[m];
        ++r.runs;
        if (r.first_error.empty()) r.first_error = std::string("normalisation: ") + e.what();
      }
      continue;
    }
    for (const std::string& m : names) {
      const std::optional<Outcome> ga = run_ga_method(m, sc, seed, opt);
      score(rows[m], ga ? *ga : run_host_method(m, sc, opt), sc, yaw, opt.gene_stats,
            kept.size());
    }
    if (opt.gene_stats) kept.push_back(std::move(sc));
  }
}

void print_header(const Options& opt) {
  std::printf("limited_rotation: %d seeds, 4096 samples, inclination 70°, paper distortion "
              "(K = 0.2·I, bias 0.5) and noise (σ 0.024 × %g), accelerometer σ 0.003 g × %g; "
              "λ = %g, GA %u generations (GA path %s)\n",
              opt.seeds, opt.noise_factor * opt.mag_noise_factor,
              opt.noise_factor * opt.accel_noise_factor, opt.lambda, opt.generations,
              fastga::path_name(core::preset_paper()));
  std::printf("heading: tilt-compensated with the true attitude, headings every 5° at pitch and "
              "roll in {-e, -e/2, 0, e/2, e}, e = min(envelope, 60°); yaw-only: level only\n\n");
  std::printf("%-9s %-16s %7s %10s %10s %10s %10s %10s\n", "envelope", "method", "ok",
              "RMS mean", "RMS worst", "max worst", "level RMS", "|X| rms");
}

// One envelope's rows of the table; for yaw-only also their scores at kYawScoreTiltDeg.
void print_rows(const std::string& label, const std::vector<std::string>& names,
                const std::map<std::string, Row>& rows, bool yaw) {
  for (const std::string& m : names) {
    const Row& r = rows.at(m);
    const std::string okn = std::to_string(r.ok) + "/" + std::to_string(r.runs);
    if (r.ok == 0) {
      std::printf("%s %-16s %7s   all failed: %s\n", label.c_str(), m.c_str(), okn.c_str(),
                  r.first_error.c_str());
      continue;
    }
    std::printf("%s %-16s %7s %9.3f° %9.3f° %9.2f° %9.3f° %10.4f\n", label.c_str(),
                m.c_str(), okn.c_str(), r.rms_sum / r.ok, r.rms_worst, r.max_worst,
                r.level_sum / r.ok, r.field_rms_sum / r.ok);
    if (r.ok < r.runs) std::printf("%-9s %-16s first failure: %s\n", "", "", r.first_error.c_str());
  }
  if (!yaw) return;
  std::printf("yaw-only scored at pitch and roll in {-%g, -%g, 0, %g, %g}°, every 5° of "
              "heading:\n",
              kYawScoreTiltDeg, kYawScoreTiltDeg / 2, kYawScoreTiltDeg / 2, kYawScoreTiltDeg);
  for (const std::string& m : names) {
    const Row& r = rows.at(m);
    if (r.ok > 0)
      std::printf("%s %-16s %7d %9.3f° %9.3f°  (RMS mean, RMS worst)\n", label.c_str(),
                  m.c_str(), r.ok, r.tilt_sum / r.ok, r.tilt_worst);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"limited_rotation: heading error of ga, ga+accel, rls, lm, lm+accel and the "
               "reduced models on a vehicle that cannot tumble"};
  bench::add_options(app, opt);
  CLI11_PARSE(app, argc, argv);
  if (opt.quick) {
    opt.envelopes = {"30", "yaw"};
    opt.seeds = 1;
    opt.generations = 1500;
  }
  const auto t0 = std::chrono::steady_clock::now();
  print_header(opt);
  std::vector<bool> matched(opt.max_rms.size(), false);
  std::vector<std::string> violations;
  for (const std::string& env_name : opt.envelopes) {
    const bool yaw = env_name == "yaw";
    const std::optional<double> env = envelope_of(env_name);
    if (!env) return 2;
    const std::vector<std::string> names = method_names(opt, yaw);
    std::map<std::string, Row> rows;
    for (const std::string& m : names) rows[m];  // every row printed, even with no seed run
    std::vector<bench::Scenario> kept;  // --gene-stats only
    run_envelope(opt, *env, yaw, names, rows, kept);
    // Padded here: printf counts bytes, and ± and ° take two each.
    std::string label = yaw ? "yaw-only" : "±" + env_name + "°";
    while (label.size() < (yaw ? 9u : 11u)) label += ' ';
    print_rows(label, names, rows, yaw);
    if (opt.gene_stats)
      for (const std::string& m : names) print_gene_stats(label, m, rows[m], kept, yaw);
    check_bounds(opt.max_rms, env_name, rows, matched, violations);
    std::fflush(stdout);
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\n%.1f s\n", secs);
  for (size_t i = 0; i < matched.size(); ++i)
    if (!matched[i]) violations.push_back(opt.max_rms[i] + ": no such row in the table");
  for (const std::string& v : violations)
    std::fprintf(stderr, "limited_rotation: --max-rms %s\n", v.c_str());
  return violations.empty() ? 0 : 1;
}
