// From a recording in input units to the core's Dataset (int16 counts with their scale), its
// normalisation, and the normalised samples the host estimators work on.
//
// Counts: when every magnetometer value of the dataset is an integer in int16 range (raw sensor
// counts), the counts are the values and the unit is 1. Otherwise the values are quantised with
// unit u = max|value| / 30000 (rounded to float, the type the board stores): the largest value
// becomes ±30000 counts, and the quantisation error is at most u/2 = max|value| / 60000, under
// 2·10⁻⁵ of the largest value, far below any magnetometer's noise. A recording whose preamble
// declares its count (csv.hpp) is quantised on that count instead: the sensor's own counts. The accelerometer, when
// present, is quantised the same way on its own unit.
//
// Subsampling: a recording longer than the dataset's capacity (4096) keeps the samples
// floor(k·n/4096), k = 0..4095: evenly spread over the whole recording, deterministic, and the
// same on every run.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "ahrs/core/dataset.hpp"
#include "ahrs/core/normalise.hpp"
#include "ahrs/hostcal/csv.hpp"
#include "ahrs/hostcal/types.hpp"

namespace ahrs::hostcal {

struct DatasetInfo {
  double mag_unit = 1.0;      // input units per count (equals Dataset::mag_scale exactly)
  bool mag_integer = false;   // the values were integer counts, taken as they are
  double acc_unit = 0.0;      // 0 when the recording has no accelerometer
  uint32_t count = 0;         // samples in the dataset
  std::size_t source_count = 0;  // samples in the recording
  std::vector<uint32_t> picked;  // recording index of each dataset sample
};

// Indices floor(k·n/capacity) for k < capacity when n > capacity, else 0..n-1.
std::vector<uint32_t> subsample_indices(std::size_t n, uint32_t capacity = core::kDatasetCapacity);

// Fills out (which must be zero-initialised or reused whole) from the recording.
DatasetInfo to_dataset(const Recording& r, core::Dataset& out);

// The core's sphere-fit normalisation, or with a field strength in input units (--field).
// Throws ahrs::Error naming the recording's lines when the samples do not span three dimensions
// or the field is below one count.
core::Normalisation normalise(const core::Dataset& data, const DatasetInfo& info,
                              std::optional<double> field, const Recording& r);

// n = (counts - centre) / scale for every sample, in double.
std::vector<Vec3d> normalised_samples(const core::Dataset& data, const core::Normalisation& n);

// One value in input units, normalised the same way: (d/unit - centre) / scale.
Vec3d normalise_input(const Vec3d& d, const core::Normalisation& n, double unit);

}  // namespace ahrs::hostcal
