// limited_rotation's command line (CLI11): what main.cpp runs and how.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "ahrs/core/refine.hpp"

namespace ahrs::bench {

struct Options {
  std::vector<std::string> envelopes{"90", "45", "30", "15", "yaw"};
  int seeds = 10;
  // λ: measured over 10 seeds (bench/README.md, the accelerometer term), 64 is as good as or
  // better than 4..32 for
  // every envelope and both GA and LM; beyond it ±15° gets worse again.
  double lambda = 64.0;
  double joint_dip_weight = 9.0;  // lm-joint+vert: est::fit_yaw_joint's dip weight
  uint32_t generations = 7500;
  // ga+lm, ga+accel+lm: the default on-device method's generations and trial cap, unless set
  // (to measure accuracy against them).
  uint32_t onboard_generations = ahrs::core::kOnboardGenerations;
  uint32_t refine_iterations = ahrs::core::kOnboardRefineIterations;
  bool quick = false;
  double noise_factor = 1.0;  // times the paper's magnetometer and the accelerometer noise
  // Each sensor's noise alone, on top of noise_factor: an O(σ²) bias of one term shows as
  // a heading error quadratic in that sensor's factor.
  double mag_noise_factor = 1.0;
  double accel_noise_factor = 1.0;
  std::vector<std::string> methods;  // empty: all
  bool gene_stats = false;
  // lm+accel+nc-true: the σ handed to the fit is the simulator's times this (how much a wrong σ,
  // e.g. inflated by model error on a real sensor, costs).
  double nc_sigma_scale = 1.0;
  // "ENVELOPE/METHOD=DEG": that row's mean heading RMS must be at most DEG on every seed's fit.
  std::vector<std::string> max_rms;
};

// Every option of limited_rotation, registered on app into opt.
void add_options(CLI::App& app, Options& opt);

}  // namespace ahrs::bench
