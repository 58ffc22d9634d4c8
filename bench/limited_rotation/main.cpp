// limited_rotation: heading error of every calibration method on a vehicle that yaws freely but
// pitches and rolls only within an envelope (issue 9). For each envelope and seed: the vehicle
// simulator's 4096 samples (inclination 70°, the paper's distortion and noise, an accelerometer;
// firmware/sim vehicle_sim.hpp) through magcal's path (scenario.hpp), then
//   ga          the paper's GA and fitness (daemon/fastga: bit-identical to the board's, faster)
//   ga+accel    the same GA with the accelerometer term, weight λ (GaSettings::dip_weight)
//   rls         the paper's RLS (6 coefficients)
//   lm          Levenberg-Marquardt, magnitude term only
//   lm+accel    Levenberg-Marquardt with the same accelerometer term as the GA
// and for the yaw-only manoeuvre the reduced model {Δx0, Δx1, k00, k10, k11} (the rest fixed
// at 0), magnitude only and with the accelerometer term: lm-reduced(+accel), and
// ga-reduced(+accel) once the core GA has a gene mask. (With the vertical genes fixed the dip
// cannot be made constant on the sphere fit's normalisation, so the term may hurt there.)
// The metric is the tilt-compensated heading against the truth over headings within the
// envelope (scenario.hpp); a failed fit (the method's own guards) is counted, not averaged.
// Prints one table: per envelope and method the fits that succeeded, heading RMS mean and worst
// over the seeds, the worst maximum error, and the field-magnitude residual. Exit 0 when it ran
// (targets are reported in the table, not asserted), 2 on bad options.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "ahrs/core/ga.hpp"
#include "ahrs/fastga/fastga.hpp"
#include "ahrs/hostcal/error.hpp"
#include "scenario.hpp"

namespace {

using ahrs::est::Genes9;
using namespace ahrs;

struct Options {
  std::vector<std::string> envelopes{"90", "45", "30", "15", "yaw"};
  int seeds = 10;
  // λ: measured over 10 seeds (report of issue 9), 64 is as good as or better than 4..32 for
  // every envelope and both GA and LM; beyond it ±15° gets worse again.
  double lambda = 64.0;
  uint32_t generations = 7500;
  bool quick = false;
  double noise_factor = 1.0;  // times the paper's magnetometer and the accelerometer noise
};

// The yaw-only manoeuvre: level with a wobble of at most this much in pitch and roll (a real
// hull is never exactly level, and an exactly planar dataset has no sphere fit at all).
constexpr double kYawWobbleDeg = 2.0;

// GaSettings::gene_mask arrives with the lead's core change; until then ga-reduced is skipped.
template <class S>
constexpr bool kHasGeneMask = requires(S s) { s.gene_mask; };

struct Outcome {
  bool ok = false;
  std::string error;
  Genes9 genes{};
};

template <class S = core::GaSettings>
Outcome run_ga(const bench::Scenario& sc, uint64_t seed, float lambda, uint16_t mask,
               uint32_t generations) {
  S s = core::preset_paper();
  s.seed = seed;
  s.generations = generations;
  s.dip_weight = lambda;
  if constexpr (kHasGeneMask<S>) s.gene_mask = mask;
  core::GaResult r{};
  Outcome o;
  const core::Status st = fastga::run_ga(*sc.data, sc.norm, s, r);
  if (st != core::Status::ok) {
    o.error = core::status_text(st);
    return o;
  }
  o.ok = true;
  for (int j = 0; j < 9; ++j) o.genes[j] = r.genes.s[j];
  return o;
}

Outcome from_fit(const est::Fit& f) { return Outcome{f.ok(), f.error, f.genes}; }

Outcome run_lm(const bench::Scenario& sc, double lambda, uint16_t mask) {
  est::LmOptions o;
  o.gene_mask = mask;
  if (lambda > 0) {
    o.gravity = sc.gravity;
    o.dip_weight = lambda;
  }
  return from_fit(est::fit_lm(sc.normalised, o));
}

struct Row {
  int ok = 0, runs = 0;
  double rms_sum = 0, rms_worst = 0, max_worst = 0, field_rms_sum = 0, level_sum = 0;
  std::string first_error;
};

double field_rms(const bench::Scenario& sc, const Genes9& g) {
  double sq = 0;
  for (const est::Vec3d& n : sc.normalised) {
    const est::Vec3d x = est::correct(g, n);
    const double r = 1.0 - std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    sq += r * r;
  }
  return std::sqrt(sq / static_cast<double>(sc.normalised.size()));
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  CLI::App app{"limited_rotation: heading error of ga, ga+accel, rls, lm, lm+accel and the "
               "reduced models on a vehicle that cannot tumble (issue 9)"};
  app.add_option("--envelopes", opt.envelopes,
                 "pitch/roll envelopes in degrees (>= 90: every attitude), or 'yaw' (level, "
                 "±2° wobble)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--seeds", opt.seeds, "seeds per envelope")->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--lambda", opt.lambda, "weight of the accelerometer term")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--generations", opt.generations, "GA generations (paper: 7500)")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  app.add_option("--noise-factor", opt.noise_factor,
                 "scale both sensors' noise (1: the paper's; 0: noise-free, to separate the "
                 "method's bias from the noise)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_flag("--quick", opt.quick,
               "smoke run: envelopes 30 and yaw, 1 seed, 1500 generations");
  CLI11_PARSE(app, argc, argv);
  if (opt.quick) {
    opt.envelopes = {"30", "yaw"};
    opt.seeds = 1;
    opt.generations = 1500;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("limited_rotation: %d seeds, 4096 samples, inclination 70°, paper distortion "
              "(K = 0.2·I, bias 0.5) and noise (σ 0.024 × %g), accelerometer σ 0.003 g × %g; "
              "λ = %g, GA %u generations (evaluator %s)\n",
              opt.seeds, opt.noise_factor, opt.noise_factor, opt.lambda, opt.generations, fastga::fastest_evaluator().name);
  std::printf("heading: tilt-compensated with the true attitude, headings every 5° at pitch and "
              "roll in {-e, -e/2, 0, e/2, e}, e = min(envelope, 60°); yaw-only: level only\n\n");
  std::printf("%-9s %-16s %7s %10s %10s %10s %10s %10s\n", "envelope", "method", "ok",
              "RMS mean", "RMS worst", "max worst", "level RMS", "|X| rms");
  const float lambda = static_cast<float>(opt.lambda);
  for (const std::string& env_name : opt.envelopes) {
    const bool yaw = env_name == "yaw";
    double env = kYawWobbleDeg;
    if (!yaw) {
      try {
        env = std::stod(env_name);
      } catch (const std::exception&) {
        std::fprintf(stderr, "limited_rotation: --envelopes: '%s' is not a number or 'yaw'\n",
                     env_name.c_str());
        return 2;
      }
      if (!(env > 0.0 && env <= 180.0)) {
        std::fprintf(stderr, "limited_rotation: --envelopes: %s is outside (0, 180]\n",
                     env_name.c_str());
        return 2;
      }
    }
    std::vector<std::string> names{"ga", "ga+accel", "rls", "lm", "lm+accel"};
    if (yaw) {
      if constexpr (kHasGeneMask<core::GaSettings>) {
        names.push_back("ga-reduced");
        names.push_back("ga-reduced+accel");
      }
      names.push_back("lm-reduced");
      names.push_back("lm-reduced+accel");
    }
    std::map<std::string, Row> rows;
    for (int seed = 1; seed <= opt.seeds; ++seed) {
      bench::Scenario sc;
      try {
        sim::VehicleSettings vs = sim::vehicle_preset(env, static_cast<uint64_t>(seed));
        vs.noise_sigma *= opt.noise_factor;
        vs.accel_sigma *= opt.noise_factor;
        sc = bench::make_scenario(vs);
      } catch (const hostcal::UserError& e) {
        for (const std::string& m : names) {
          Row& r = rows[m];
          ++r.runs;
          if (r.first_error.empty()) r.first_error = std::string("normalisation: ") + e.what();
        }
        continue;
      }
      for (const std::string& m : names) {
        Outcome o;
        if (m == "ga") o = run_ga(sc, seed, 0.0f, est::kAllGenes, opt.generations);
        if (m == "ga+accel") o = run_ga(sc, seed, lambda, est::kAllGenes, opt.generations);
        if (m == "ga-reduced") o = run_ga(sc, seed, 0.0f, est::kYawGenes, opt.generations);
        if (m == "ga-reduced+accel")
          o = run_ga(sc, seed, lambda, est::kYawGenes, opt.generations);
        if (m == "rls") o = from_fit(est::fit_rls(sc.normalised, {}));
        if (m == "lm") o = run_lm(sc, 0.0, est::kAllGenes);
        if (m == "lm+accel") o = run_lm(sc, opt.lambda, est::kAllGenes);
        if (m == "lm-reduced") o = run_lm(sc, 0.0, est::kYawGenes);
        if (m == "lm-reduced+accel") o = run_lm(sc, opt.lambda, est::kYawGenes);
        Row& r = rows[m];
        ++r.runs;
        if (!o.ok) {
          if (r.first_error.empty()) r.first_error = o.error;
          continue;
        }
        const bench::HeadingError h = bench::heading_error(sc, o.genes, yaw);
        ++r.ok;
        r.rms_sum += h.rms_deg;
        r.rms_worst = std::max(r.rms_worst, h.rms_deg);
        r.level_sum += h.level_rms_deg;
        r.max_worst = std::max(r.max_worst, h.max_deg);
        r.field_rms_sum += field_rms(sc, o.genes);
      }
    }
    // Padded here: printf counts bytes, and ± and ° take two each.
    std::string label = yaw ? "yaw-only" : "±" + env_name + "°";
    while (label.size() < (yaw ? 9u : 11u)) label += ' ';
    for (const std::string& m : names) {
      const Row& r = rows[m];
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
    std::fflush(stdout);
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\n%.1f s\n", secs);
  return 0;
}
