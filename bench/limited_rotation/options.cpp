#include "options.hpp"

#include <exception>

namespace ahrs::bench {
namespace {

// The data and the GA: envelopes, seeds, the accelerometer term's weight, generations, noise.
void add_run_options(CLI::App& app, Options& opt) {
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
  app.add_option("--joint-dip-weight", opt.joint_dip_weight,
                 "lm-joint+vert: weight of the squared dip residuals against the magnitude's")
      ->check(CLI::Range(0.001, 1e5))
      ->capture_default_str();
  app.add_option("--generations", opt.generations, "GA generations (paper: 7500)")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  app.add_option("--onboard-generations", opt.onboard_generations,
                 "ga+lm, ga+accel+lm: GA generations before the refinement")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  app.add_option("--refine-iterations", opt.refine_iterations,
                 "ga+lm, ga+accel+lm: refinement trials at most")
      ->check(CLI::Range(1u, ahrs::core::kMaxRefineIterations))
      ->capture_default_str();
  app.add_option("--noise-factor", opt.noise_factor,
                 "scale both sensors' noise (1: the paper's; 0: noise-free, to separate the "
                 "method's bias from the noise)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--mag-noise-factor", opt.mag_noise_factor,
                 "scale the magnetometer noise alone (on top of --noise-factor)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--accel-noise-factor", opt.accel_noise_factor,
                 "scale the accelerometer noise alone (on top of --noise-factor)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
}

// Which methods, their diagnostics, and the bounds that make the run a test.
void add_method_options(CLI::App& app, Options& opt) {
  app.add_option("--methods", opt.methods,
                 "run only these methods (comma-separated names as in the table)")
      ->delimiter(',');
  app.add_option("--nc-sigma-scale", opt.nc_sigma_scale,
                 "lm+accel+nc-true: hand the fit the simulator's σ times this")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  app.add_flag("--gene-stats", opt.gene_stats,
               "per envelope and method: each gene's mean signed error against the truth, its "
               "standard deviation over the seeds, and the heading RMS split into the part of "
               "the mean error (bias) and the rest (variance)");
  app.add_option("--max-rms", opt.max_rms,
                 "ENVELOPE/METHOD=DEG (repeatable): exit 1 unless that row's mean heading RMS is "
                 "at most DEG and it succeeded on every seed, e.g. 30/lm+accel+nw=0.5")
      ->check([](const std::string& v) -> std::string {
        const size_t slash = v.find('/'), eq = v.find('=');
        if (slash == std::string::npos || eq == std::string::npos || eq < slash)
          return "'" + v + "' is not ENVELOPE/METHOD=DEG";
        try {
          (void)std::stod(v.substr(eq + 1));
        } catch (const std::exception&) {
          return "'" + v + "': DEG is not a number";
        }
        return "";
      });
  app.add_flag("--quick", opt.quick,
               "smoke run: envelopes 30 and yaw, 1 seed, 1500 generations");
}

}  // namespace

void add_options(CLI::App& app, Options& opt) {
  add_run_options(app, opt);
  add_method_options(app, opt);
}

}  // namespace ahrs::bench
