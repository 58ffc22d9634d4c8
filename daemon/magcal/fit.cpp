// magcal fit: CSV in, one JSON result out.
#include <iostream>
#include <memory>

#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/error.hpp"
#include "ahrs/hostcal/result.hpp"
#include "commands.hpp"

namespace ahrs::magcal {

CLI::App* add_fit(CLI::App& app, FitOptions& o) {
  CLI::App* c = app.add_subcommand("fit", "Calibrate a CSV recording; print one JSON result");
  c->footer(
      "Reads CSV whose header (the first line naming mx, my, mz; earlier lines are skipped) "
      "names the magnetometer columns; '-' reads standard input. Prints one JSON object: the "
      "correction corrected = D - K*D - bias in input units, the genes in normalised units, "
      "the normalisation and the fitness. Recordings longer than 4096 samples are subsampled "
      "evenly (samples floor(k*n/4096)); values that are not integer counts are quantised to "
      "int16 with unit max|value|/30000.\n"
      "Exit codes: 0 success, 1 bad input, 2 usage, 3 calibration failed (mirror or degenerate "
      "solution).");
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
  c->add_option("--field", o.field,
                "field strength in input units for the normalisation scale (default: sphere fit)")
      ->check(CLI::PositiveNumber);
  c->add_option("FILE", o.file, "CSV recording, or - for standard input")->required();
  return c;
}

void run_fit(const FitOptions& o) {
  const Method* method = find_method(o.method);
  if (method == nullptr)
    throw UsageError("fit: unknown method '" + o.method + "' (known: " + method_names() + ")");
  const hostcal::Recording rec = hostcal::read_csv(o.file);
  // 48 KB: on the heap, not the stack.
  auto data = std::make_unique<core::Dataset>();
  const hostcal::DatasetInfo info = hostcal::to_dataset(rec, *data);
  const core::Normalisation norm = hostcal::normalise(*data, info, o.field, rec);
  const std::vector<hostcal::Vec3d> normalised = hostcal::normalised_samples(*data, norm);
  const MethodInput in{*data, norm, normalised, o};
  const hostcal::FitReport report = run_method(*method, in, info, rec.source);
  std::cout << hostcal::fit_result_json(report).dump(2) << std::endl;
}

}  // namespace ahrs::magcal
