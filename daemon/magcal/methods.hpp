// magcal's calibration methods, dispatched by name through one small table (methods.cpp).
// Adding a method is one table entry: a name, a one-line summary and a function from the
// prepared dataset to genes in normalised units. Everything around it (reading, normalising,
// the core's mirror and degeneracy guards, the fitness, conversion to input units, JSON) is
// shared, so every method is judged and reported the same way.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/core/quality.hpp"
#include "ahrs/error.hpp"
#include "ahrs/hostcal/dataset.hpp"
#include "ahrs/hostcal/result.hpp"
#include "ahrs/hostcal/types.hpp"
#include "export_option.hpp"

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
  // The accelerometer term (firmware/core fitness.hpp), used when the CSV has ax, ay, az:
  // its weight λ (bench/limited_rotation: 64 is as good as or better than 4..32 on every
  // envelope), or none with no_accel.
  float accel_weight = 64.0f;
  bool no_accel = false;
  float accel_tolerance = 0.1f;  // |a| within 1 g ± this for a sample to enter the term
  // lm with the accelerometer term: the correction of the O(σ²) bias that magnetometer noise gives
  // the minimum of F (bench/README, "The accelerometer term on a vehicle that cannot tumble"):
  // "weighted" (LmOptions::noise_weighted, no σ needed), "aware" (noise_aware, σ estimated from the
  // residual) or "off" (--plain-lm, the GA's own F). Without the term F is the magnitude alone,
  // whose bias the estimators do not correct.
  std::string lm_noise = "weighted";
  std::string model = "full";    // full | yaw | auto (the core's choose_gene_mask)
  // The field-radius gate's range in input units; off unless given (magcal does not know the
  // CSV's unit; a board's is µT, 15..100).
  std::optional<std::pair<float, float>> radius_range;
  // The residual gate (the board's 0.05). On yaw-only data the sphere fit's scale is about the
  // horizontal field, so the same noise is a larger share of it.
  float residual_max = 0.05f;
  float dip_spread_max_deg = 2.0f;  // the dip-spread gate (the board's 2°)
  // Both also pass up to this many times their noise of consecutive samples (the board's 1.5;
  // 0: the fixed limits alone).
  float noise_factor = 1.5f;
  std::string out;  // result file, written atomically; empty: standard output
  // --location (location.hpp): WMM's declination in the result and its field as a gate.
  std::string location;                 // LAT,LON[,HEIGHT]; empty: none
  std::string date;                     // empty: today
  std::string input_unit = "uT";        // the CSV's magnetometer unit, for the strength check
  // The measured strength includes the soft iron's gain (the rouv preset's is +22%); WMM's own
  // error (about 150 nT, 0.2° in inclination) and local anomalies fit well inside both.
  float wmm_field_tolerance_pct = 30.0f;
  float wmm_dip_tolerance_deg = 3.0f;
  ExportOptions exporting;  // --format, --units
};

struct MethodInput {
  const core::Dataset& data;
  const core::Normalisation& norm;
  std::span<const hostcal::Vec3d> normalised;  // the dataset's samples, (counts - centre)/scale
  const FitOptions& options;
  uint16_t gene_mask = 0x1ff;  // genes fitted (bit i = gene i); the others stay 0
  float dip_weight = 0.0f;     // accelerometer term's λ; 0: off (no accelerometer, --no-accel)
  // Per sample its unit gravity direction as the core computes it (zero: none); empty when off.
  std::span<const hostcal::Vec3d> gravity = {};
};

// error (Failable): the method's failure, one sentence.
struct MethodResult : Failable {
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

// Runs the method, applies the core's guards (check_solution) to its genes, computes the fitness
// over the whole dataset (with the accelerometer term when on), checks the core's quality gates
// and fills the report (with its model, fixed genes and quality figures in extra). Throws
// ahrs::Error naming source and method: Fault::failed when the result is not usable (method
// error, mirror or degenerate solution), Fault::refused when a quality gate
// (firmware/core quality.hpp) refused it, with the first gate's name as its code.
hostcal::FitReport run_method(const Method& m, const MethodInput& in,
                              const hostcal::DatasetInfo& info, const std::string& source);

}  // namespace ahrs::magcal
