// magcal simulate: the paper's generator (firmware/sim) to CSV, and its truth file.
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "ahrs/error.hpp"
#include "ahrs/hostcal/atomic_file.hpp"
#include "ahrs/hostcal/truth.hpp"
#include "ahrs/sim/mag_sim.hpp"
#include "ahrs/sim/vehicle_sim.hpp"
#include "commands.hpp"

namespace ahrs::magcal {

CLI::App* add_simulate(CLI::App& app, SimulateOptions& o) {
  CLI::App* c =
      app.add_subcommand("simulate", "Simulate samples with the paper's generator; write CSV");
  c->footer(
      "The paper's generator (section 5): D = scale*(I + K)*X + bias + noise, with X the unit "
      "field at u uniform in (-pi/2, pi/2), v uniform in (-pi, pi). Writes CSV with a '#' "
      "preamble naming the units (--unit) and header mx,my,mz to standard output or --out; --truth writes the distortion and the exact "
      "correction as JSON. Both files are written atomically.\n"
      "Exit codes: 0 success, 1 output error, 2 usage.");
  c->add_option("--preset", o.preset, "distortion preset: paper (K = 0.2*I, bias 0.5, noise 0.024)")
      ->check(CLI::IsMember({"paper"}))
      ->capture_default_str();
  c->add_option("--seed", o.seed, "PRNG seed")->capture_default_str();
  c->add_option("--samples", o.samples, "number of samples")
      ->check(CLI::Range(1u, 1000000u))
      ->capture_default_str();
  c->add_option("--truth", o.truth, "write the truth JSON (distortion and exact correction) here");
  c->add_option("--out", o.out, "write the CSV here (atomically) instead of standard output");
  c->add_option("--field-scale", o.field_scale,
                "field strength in output units (e.g. 48 for uT, 2000 for counts); the preset's "
                "bias and noise scale with it")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--unit", o.unit, "unit label for the truth file; 'counts' rounds to integers")
      ->capture_default_str();
  c->add_option("--noise", o.noise, "Gaussian noise sigma per axis, output units")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--K", o.K, "lower-triangular distortion k00,k10,k11,k20,k21,k22 (paper order)")
      ->expected(6)
      ->delimiter(',');
  c->add_option("--bias", o.bias, "hard iron bx,by,bz in output units")->expected(3)->delimiter(',');
  c->add_option("--envelope", o.envelope,
                "a vehicle that yaws freely and pitches/rolls within +-DEG (>= 90: every "
                "attitude), with an accelerometer: columns mx,my,mz,ax,ay,az (ax..az in g, "
                "sigma 0.003 g)")
      ->check(CLI::Range(0.0, 180.0));
  c->add_option("--inclination", o.inclination, "field inclination for --envelope, degrees")
      ->check(CLI::Range(-90.0, 90.0))
      ->capture_default_str();
  return c;
}

void run_simulate(const SimulateOptions& o) {
  sim::SimSettings s = sim::preset_paper();
  const bool custom = o.noise || !o.K.empty() || !o.bias.empty();
  s.seed = o.seed;
  s.samples = o.samples;
  s.distortion.scale = o.field_scale;
  s.noise_sigma = o.noise ? *o.noise : s.noise_sigma * o.field_scale;
  for (int i = 0; i < 3; ++i)
    s.distortion.bias[i] = o.bias.empty() ? s.distortion.bias[i] * o.field_scale : o.bias[i];
  if (!o.K.empty()) {
    const double* k = o.K.data();
    const double K[3][3] = {{k[0], 0, 0}, {k[1], k[2], 0}, {k[3], k[4], k[5]}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.distortion.K[i][j] = K[i][j];
  }
  s.integer = o.unit == "counts";
  sim::MagSim gen;
  if (gen.start(s) != core::Status::ok)
    throw Error(Fault::usage,
                "simulate: invalid settings: every value must be finite, 1 + k_ii > 0, "
                "--field-scale > 0 and --noise >= 0");

  hostcal::Mat3d K{};
  hostcal::Vec3d bias{};
  for (int i = 0; i < 3; ++i) {
    bias[i] = s.distortion.bias[i];
    for (int j = 0; j < 3; ++j) K[i][j] = s.distortion.K[i][j];
  }
  hostcal::Truth truth = hostcal::truth_from_distortion(K, bias, s.distortion.scale);
  truth.preset = custom || o.envelope ? "custom" : o.preset;
  truth.seed = s.seed;
  truth.samples = s.samples;
  truth.noise_sigma = s.noise_sigma;
  truth.unit = o.unit;

  // The preamble magcal fit reads (hostcal csv.hpp): the units, one word each.
  std::string csv = "# ahrsbench simulate: the paper's generator\n";
  if (!o.unit.empty() && o.unit.find_first_of(" \t(),#") == std::string::npos)
    csv += "# mag: " + o.unit + "\n";
  csv += o.envelope ? "# acc: g\nmx,my,mz,ax,ay,az\n" : "mx,my,mz\n";
  csv.reserve(csv.size() + 40u * s.samples);
  if (o.envelope) {
    sim::VehicleSettings v = sim::vehicle_preset(*o.envelope, s.seed);
    v.distortion = s.distortion;
    v.noise_sigma = s.noise_sigma;
    v.samples = s.samples;
    v.inclination_deg = o.inclination;
    sim::VehicleSim vgen;
    if (vgen.start(v) != core::Status::ok)
      throw Error(Fault::usage, "simulate: invalid vehicle settings (--envelope, --inclination)");
    sim::VehicleSample vs{};
    while (vgen.next(vs)) {
      const double* m = vs.mag;
      if (s.integer)
        fmt::format_to(std::back_inserter(csv), "{:.0f},{:.0f},{:.0f},", m[0] + 0.0, m[1] + 0.0,
                       m[2] + 0.0);
      else
        fmt::format_to(std::back_inserter(csv), "{:.9g},{:.9g},{:.9g},", m[0], m[1], m[2]);
      fmt::format_to(std::back_inserter(csv), "{:.6f},{:.6f},{:.6f}\n", vs.acc[0], vs.acc[1],
                     vs.acc[2]);
    }
  }
  double d[3];
  while (!o.envelope && gen.next(d)) {
    // + 0.0 turns a rounded -0 into 0.
    if (s.integer)
      fmt::format_to(std::back_inserter(csv), "{:.0f},{:.0f},{:.0f}\n", d[0] + 0.0, d[1] + 0.0,
                     d[2] + 0.0);
    else
      fmt::format_to(std::back_inserter(csv), "{:.9g},{:.9g},{:.9g}\n", d[0], d[1], d[2]);
  }
  // Files first: when one cannot be written nothing reaches standard output.
  if (!o.truth.empty()) hostcal::write_truth(o.truth, truth);
  if (!o.out.empty()) {
    hostcal::write_file_atomic(o.out, csv);
  } else {
    std::cout << csv << std::flush;
    if (!std::cout) throw Error(Fault::io, "<stdout>: cannot write");
  }
}

}  // namespace ahrs::magcal
