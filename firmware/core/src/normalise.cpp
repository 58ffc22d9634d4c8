#include "ahrs/core/normalise.hpp"

#include <math.h>

namespace ahrs::core {
namespace {

// Own absolute value and maximum: the normalisation is part of the GA path, where no libm call
// other than sqrtf is allowed.
constexpr double abs_d(double v) { return v < 0.0 ? -v : v; }

// Solves the 4x4 system m·x = r by Gaussian elimination with partial pivoting, in place.
// Returns false when a pivot is negligible against the matrix's largest entry (singular system).
bool solve4(double m[4][4], double r[4], double x[4]) {
  double largest = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) if (abs_d(m[i][j]) > largest) largest = abs_d(m[i][j]);
  if (!(largest > 0.0)) return false;
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int row = col + 1; row < 4; ++row)
      if (abs_d(m[row][col]) > abs_d(m[pivot][col])) pivot = row;
    if (abs_d(m[pivot][col]) <= largest * 1e-12) return false;
    if (pivot != col) {
      for (int j = 0; j < 4; ++j) {
        const double t = m[col][j];
        m[col][j] = m[pivot][j];
        m[pivot][j] = t;
      }
      const double t = r[col];
      r[col] = r[pivot];
      r[pivot] = t;
    }
    for (int row = col + 1; row < 4; ++row) {
      const double f = m[row][col] / m[col][col];
      for (int j = col; j < 4; ++j) m[row][j] -= f * m[col][j];
      r[row] -= f * r[col];
    }
  }
  for (int row = 3; row >= 0; --row) {
    double acc = r[row];
    for (int j = row + 1; j < 4; ++j) acc -= m[row][j] * x[j];
    x[row] = acc / m[row][row];
  }
  return true;
}

// Least-squares sphere |p - c|² = R² written linearly as |p|² = 2c·p + (R² - |c|²) and solved by
// normal equations in coordinates shifted by the first sample (the shift only improves
// conditioning; it plays no part in the result). centre in counts, radius² in counts².
Status sphere_fit(const Dataset& data, double centre[3], double& radius2) {
  if (data.count < static_cast<uint32_t>(kGeneCount)) return Status::too_few_samples;
  if (data.count > kDatasetCapacity) return Status::capacity_exceeded;
  const RawSample& first = data.samples[0];
  double ata[4][4] = {};
  double atb[4] = {};
  for (uint32_t i = 0; i < data.count; ++i) {
    const RawSample& s = data.samples[i];
    const double row[4] = {static_cast<double>(s.mag[0] - first.mag[0]),
                           static_cast<double>(s.mag[1] - first.mag[1]),
                           static_cast<double>(s.mag[2] - first.mag[2]), 1.0};
    const double b = row[0] * row[0] + row[1] * row[1] + row[2] * row[2];
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) ata[j][k] += row[j] * row[k];
      atb[j] += row[j] * b;
    }
  }
  double x[4];
  if (!solve4(ata, atb, x)) return Status::degenerate_data;
  // x = (2cx, 2cy, 2cz, R² - |c|²) in shifted coordinates.
  const double c[3] = {0.5 * x[0], 0.5 * x[1], 0.5 * x[2]};
  radius2 = x[3] + (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  if (!(radius2 > 0.0) || !(radius2 < 1e300)) return Status::degenerate_data;
  for (int j = 0; j < 3; ++j) centre[j] = c[j] + static_cast<double>(first.mag[j]);
  return Status::ok;
}

}  // namespace

Status normalise_sphere_fit(const Dataset& data, Normalisation& out) {
  double centre[3];
  double radius2 = 0.0;
  const Status st = sphere_fit(data, centre, radius2);
  if (st != Status::ok) return st;
  // sqrtf of the float-rounded value keeps libm's double sqrt out of the path.
  const float radius = sqrtf(static_cast<float>(radius2));
  // A radius below one count cannot be resolved by an int16 sensor.
  if (!(radius >= 1.0f)) return Status::degenerate_data;
  for (int j = 0; j < 3; ++j) out.centre[j] = static_cast<float>(centre[j]);
  out.scale = radius;
  return Status::ok;
}

Status normalise_with_field(const Dataset& data, float field_counts, Normalisation& out) {
  if (!(field_counts >= 1.0f) || !(field_counts < 3.0e38f)) return Status::invalid_settings;
  const Status st = normalise_sphere_fit(data, out);
  if (st != Status::ok) return st;
  out.scale = field_counts;
  return Status::ok;
}

}  // namespace ahrs::core
