// The paper's distorted field in integer counts (3000 counts per unit field, 0.015 µT per
// count), as a board would have collected it: what ahrsd's unit tests replay and upload.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "ahrs/sim/mag_sim.hpp"
#include "replay.hpp"

namespace daemon_test {

inline std::unique_ptr<ahrs::core::Dataset> counts_dataset(uint32_t n, uint64_t seed) {
  ahrs::sim::SimSettings s = ahrs::sim::preset_paper();
  s.distortion.scale = 3000.0;
  for (double& b : s.distortion.bias) b *= 3000.0;
  s.noise_sigma *= 3000.0;
  s.samples = n;
  s.seed = seed;
  s.integer = true;
  ahrs::sim::MagSim sim;
  EXPECT_EQ(sim.start(s), ahrs::core::Status::ok);
  auto d = ahrs::ahrsd::make_dataset();
  d->mag_scale = 0.015f;
  double v[3];
  while (sim.next(v)) {
    ahrs::core::RawSample& r = d->samples[d->count++];
    for (int k = 0; k < 3; ++k) {
      r.mag[k] = static_cast<int16_t>(v[k]);
      r.acc[k] = 0;
    }
  }
  return d;
}

}  // namespace daemon_test
