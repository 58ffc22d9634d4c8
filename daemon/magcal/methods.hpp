// magcal's calibration methods, dispatched by name through one small table (methods.cpp).
// Adding a method is one table entry: a name, a one-line summary and a function from the
// prepared dataset to genes in normalised units. Everything around it (reading, normalising,
// the core's mirror and degeneracy guards, the fitness, conversion to input units, JSON) is
// shared, so every method is judged and reported the same way.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/result.hpp"
#include "ahrs/hostcal/types.hpp"

namespace ahrs::magcal {

struct FitOptions {
  std::string method = "ga";
  std::string preset = "paper";  // GA settings preset
  uint64_t seed = 1;
  std::optional<uint32_t> generations;
  std::optional<uint32_t> population;
  std::optional<uint32_t> subset;
  std::optional<float> tolerance;           // final mutation step t
  // |k_ii| bound. Wider than the core's default 0.5: after a sphere-fit normalisation a real
  // sensor's axes can differ more (the QMC5883L recording in ../shared/data needs k11 = -0.63),
  // and a gene held at its bound is a wrong answer. Below 1, so I - K keeps a positive diagonal.
  float gain_bound = 0.9f;
  std::optional<float> misalignment_bound;  // |k_ij| bound, i > j
  std::optional<float> bias_bound;          // |Δx_i| bound
  std::optional<double> field;  // field strength in input units; default: sphere fit
  std::string file;             // "-" for standard input
};

struct MethodInput {
  const core::Dataset& data;
  const core::Normalisation& norm;
  std::span<const hostcal::Vec3d> normalised;  // the dataset's samples, (counts - centre)/scale
  const FitOptions& options;
};

struct MethodResult {
  std::string error;             // empty on success, else one sentence
  hostcal::GeneVector genes{};   // normalised units, paper order
  uint32_t generations = 0;      // GA generations (0 for methods without)
  nlohmann::json extra = nlohmann::json::object();  // method-specific output fields
};

using MethodFn = MethodResult (*)(const MethodInput&);

struct Method {
  std::string_view name;
  std::string_view summary;
  MethodFn run;
};

std::span<const Method> methods();
const Method* find_method(std::string_view name);
std::string method_names();  // "ga, rls, ..." for help and errors

// The paper's GA (firmware/core) with the chosen preset and overrides.
MethodResult fit_ga(const MethodInput& in);

// Adapts a host estimator's result (ahrs::est::Fit: error, genes, iterations, extra) to the
// table's type, so an estimator entry is a one-line lambda.
template <class Fit>
MethodResult from_estimator(const Fit& f) {
  MethodResult r;
  r.error = f.error;
  for (std::size_t j = 0; j < r.genes.size(); ++j) r.genes[j] = f.genes[j];
  r.extra = f.extra;
  r.extra["iterations"] = f.iterations;
  return r;
}

// The calibration ran but its result is not usable (method error, mirror or degenerate
// solution): an error exit, never a result.
class CalibrationFailed : public std::runtime_error {
 public:
  explicit CalibrationFailed(const std::string& m) : std::runtime_error(m) {}
};

// Runs the method, applies the core's guards (check_solution) to its genes, computes the fitness
// over the whole dataset and fills the report. Throws CalibrationFailed naming source and method.
hostcal::FitReport run_method(const Method& m, const MethodInput& in,
                              const hostcal::DatasetInfo& info, const std::string& source);

}  // namespace ahrs::magcal
