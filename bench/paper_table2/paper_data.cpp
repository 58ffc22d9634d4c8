#include "paper_data.hpp"

#include <cmath>

#include "ahrs/hostcal/truth.hpp"
#include "ahrs/sim/mag_sim.hpp"

namespace ahrs::bench {

bool paper_dataset(uint64_t seed, double unit, core::Dataset& data, std::string& error) {
  sim::SimSettings s = sim::preset_paper();
  s.seed = seed;
  if (s.samples > core::kDatasetCapacity || !(unit > 0.0)) {
    error = "the preset's samples do not fit the dataset";
    return false;
  }
  sim::MagSim gen;
  if (gen.start(s) != core::Status::ok) {
    error = "ahrs_sim rejected the paper preset";
    return false;
  }
  double x[3];
  uint32_t i = 0;
  while (gen.next(x)) {
    core::RawSample& r = data.samples[i];
    for (int j = 0; j < 3; ++j) {
      const double c = std::round(x[j] / unit);
      if (!(std::abs(c) <= 32767.0)) {
        error = "sample " + std::to_string(i) + " is outside int16 counts";
        return false;
      }
      r.mag[j] = static_cast<int16_t>(c);
      r.acc[j] = 0;
    }
    ++i;
  }
  data.count = i;
  data.mag_scale = static_cast<float>(unit);
  data.acc_scale = 0.0f;
  return true;
}

hostcal::Correction paper_truth() {
  const sim::Distortion& d = sim::preset_paper().distortion;
  hostcal::Mat3d k{};
  hostcal::Vec3d b{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k[i][j] = d.K[i][j];
    b[i] = d.bias[i];
  }
  return hostcal::truth_from_distortion(k, b, d.scale).correction;
}

}  // namespace ahrs::bench
