// magcal's subcommands. Each registers its options on the CLI11 app and runs once parsed.
// Errors leave as ahrs::Error; main() prints them as one line and exits with its fault's code
// (exit_code_of in main.cpp: the table of magcal's exit codes).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "methods.hpp"

namespace ahrs::magcal {

struct SimulateOptions {
  std::string preset = "paper";
  uint64_t seed = 1;
  uint32_t samples = 4096;
  std::string truth;        // truth JSON path, empty for none
  std::string out;          // CSV path, empty for standard output
  double field_scale = 1.0;
  std::string unit = "unit";
  std::optional<double> noise;  // output units; default: the preset's σ times field_scale
  std::vector<double> K;        // k00 k10 k11 k20 k21 k22 (distortion)
  std::vector<double> bias;     // output units; default: the preset's times field_scale
  // A vehicle that pitches and rolls within ±envelope (firmware/sim vehicle_sim.hpp), with an
  // accelerometer (columns ax, ay, az in g); none: the paper's generator.
  std::optional<double> envelope;
  double inclination = 70.0;
};

CLI::App* add_simulate(CLI::App& app, SimulateOptions& o);
void run_simulate(const SimulateOptions& o);

CLI::App* add_fit(CLI::App& app, FitOptions& o);
void run_fit(const FitOptions& o);

}  // namespace ahrs::magcal
