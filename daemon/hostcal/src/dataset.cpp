#include "ahrs/hostcal/dataset.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ahrs/core/status.hpp"
#include "ahrs/error.hpp"

namespace ahrs::hostcal {
namespace {

// Largest count a quantised value gets: headroom below int16's 32767 for rounding.
constexpr double kFullScaleCounts = 30000.0;

bool all_int16(const std::vector<Vec3d>& values, const std::vector<uint32_t>& picked) {
  for (uint32_t i : picked)
    for (double v : values[i])
      if (v != std::floor(v) || v < -32768.0 || v > 32767.0) return false;
  return true;
}

// Returns the unit (input units per count); 0 when every value is zero.
double quantisation_unit(const std::vector<Vec3d>& values, const std::vector<uint32_t>& picked) {
  double largest = 0.0;
  for (uint32_t i : picked)
    for (double v : values[i]) largest = std::max(largest, std::fabs(v));
  // The board stores the unit as float: quantise with exactly that value.
  return static_cast<double>(static_cast<float>(largest / kFullScaleCounts));
}

// The declared count (csv.hpp's preamble) as the unit, when every value is within int16 counts
// of it; else 0. Values read as counts times it give the sensor's counts back exactly.
double declared_unit(double count, const std::vector<Vec3d>& values,
                     const std::vector<uint32_t>& picked) {
  const double unit = static_cast<double>(static_cast<float>(count));
  if (!(unit > 0.0)) return 0.0;
  for (uint32_t i : picked)
    for (double v : values[i])
      if (!(std::fabs(v / unit) <= 32767.0)) return 0.0;
  return unit;
}

int16_t to_count(double v, double unit) {
  return static_cast<int16_t>(std::lround(v / unit));
}

}  // namespace

std::vector<uint32_t> subsample_indices(std::size_t n, uint32_t capacity) {
  std::vector<uint32_t> idx;
  if (n <= capacity) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(static_cast<uint32_t>(i));
    return idx;
  }
  for (uint64_t k = 0; k < capacity; ++k) idx.push_back(static_cast<uint32_t>(k * n / capacity));
  return idx;
}

DatasetInfo to_dataset(const Recording& r, core::Dataset& out) {
  DatasetInfo info;
  info.source_count = r.mag.size();
  info.picked = subsample_indices(r.mag.size());
  info.count = static_cast<uint32_t>(info.picked.size());
  info.mag_integer = all_int16(r.mag, info.picked);
  info.mag_unit = info.mag_integer ? 1.0 : quantisation_unit(r.mag, info.picked);
  if (const double u = declared_unit(r.mag_count, r.mag, info.picked); u > 0.0) {
    info.mag_unit = u;
    info.mag_integer = false;
  }
  if (!(info.mag_unit > 0.0))  // every value zero; parse_csv rejects that already
    throw Error(Fault::input, sample_lines(r) + ": every magnetometer value is zero");
  if (r.has_acc) {
    const double u = declared_unit(r.acc_count, r.acc, info.picked);
    info.acc_unit = u > 0.0 ? u : quantisation_unit(r.acc, info.picked);
  }
  out.count = info.count;
  out.mag_scale = static_cast<float>(info.mag_unit);
  out.acc_scale = static_cast<float>(info.acc_unit);
  for (uint32_t k = 0; k < info.count; ++k) {
    core::RawSample& s = out.samples[k];
    const uint32_t i = info.picked[k];
    for (int j = 0; j < 3; ++j) {
      s.mag[j] = to_count(r.mag[i][j], info.mag_unit);
      s.acc[j] = info.acc_unit > 0.0 ? to_count(r.acc[i][j], info.acc_unit) : int16_t{0};
    }
  }
  return info;
}

core::Normalisation normalise(const core::Dataset& data, const DatasetInfo& info,
                              std::optional<double> field, const Recording& r) {
  core::Normalisation n{};
  core::Status st;
  if (field) {
    const double counts = *field / info.mag_unit;
    if (!std::isfinite(*field) || !(counts >= 1.0) || !(counts < 3.0e38))
      throw Error(Fault::input,
                  fmt::format("{}: field strength {} is not positive or is below one count "
                              "of the data ({} per count)",
                              r.source, *field, info.mag_unit));
    st = core::normalise_with_field(data, static_cast<float>(counts), n);
  } else {
    st = core::normalise_sphere_fit(data, n);
  }
  if (st != core::Status::ok)
    throw Error(Fault::input, sample_lines(r) + ": " + core::status_text(st));
  return n;
}

std::vector<Vec3d> normalised_samples(const core::Dataset& data, const core::Normalisation& n) {
  std::vector<Vec3d> out;
  out.reserve(data.count);
  for (uint32_t k = 0; k < data.count; ++k) {
    Vec3d v;
    for (int j = 0; j < 3; ++j)
      v[j] = (static_cast<double>(data.samples[k].mag[j]) - static_cast<double>(n.centre[j])) /
             static_cast<double>(n.scale);
    out.push_back(v);
  }
  return out;
}

Vec3d normalise_input(const Vec3d& d, const core::Normalisation& n, double unit) {
  Vec3d v;
  for (int j = 0; j < 3; ++j)
    v[j] = (d[j] / unit - static_cast<double>(n.centre[j])) / static_cast<double>(n.scale);
  return v;
}

}  // namespace ahrs::hostcal
