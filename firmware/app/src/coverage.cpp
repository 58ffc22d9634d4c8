#include "ahrs/app/coverage.hpp"

#include <math.h>

namespace ahrs::app {

void CoverageMeter::reset() { *this = CoverageMeter{}; }

void CoverageMeter::add(const int16_t mag[3]) {
  if (n_ == 0)
    for (int i = 0; i < 3; ++i) origin_[i] = mag[i];
  const double u[4] = {static_cast<double>(mag[0] - origin_[0]),
                       static_cast<double>(mag[1] - origin_[1]),
                       static_cast<double>(mag[2] - origin_[2]), 1.0};
  const double r2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) s_[i][j] += u[i] * u[j];
    r_[i] += u[i] * r2;
  }
  ++n_;
}

// Solves Σ u uᵀ · (2c, d) = Σ u |m|² by Gaussian elimination with partial pivoting.
bool CoverageMeter::centre(double c[3]) const {
  if (n_ < 4) return false;
  double m[4][5];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m[i][j] = s_[i][j];
    m[i][4] = r_[i];
  }
  for (int col = 0; col < 4; ++col) {
    int p = col;
    for (int row = col + 1; row < 4; ++row)
      if (fabs(m[row][col]) > fabs(m[p][col])) p = row;
    if (!(fabs(m[p][col]) > 1e-9 * (fabs(s_[col][col]) + 1.0))) return false;
    for (int j = 0; j < 5; ++j) {
      const double t = m[col][j];
      m[col][j] = m[p][j];
      m[p][j] = t;
    }
    for (int row = 0; row < 4; ++row) {
      if (row == col) continue;
      const double f = m[row][col] / m[col][col];
      for (int j = col; j < 5; ++j) m[row][j] -= f * m[col][j];
    }
  }
  for (int i = 0; i < 3; ++i) c[i] = 0.5 * m[i][4] / m[i][i] + origin_[i];
  return c[0] == c[0] && c[1] == c[1] && c[2] == c[2];
}

void CoverageMeter::refresh(const ahrs::core::Dataset& data) {
  double c[3];
  if (!centre(c)) {
    cells_ = 0;
    return;
  }
  uint32_t cells = 0;
  for (uint32_t k = 0; k < data.count; ++k) {
    const int16_t* m = data.samples[k].mag;
    const float x = static_cast<float>(m[0] - c[0]);
    const float y = static_cast<float>(m[1] - c[1]);
    const float z = static_cast<float>(m[2] - c[2]);
    const float len = sqrtf(x * x + y * y + z * z);
    if (!(len > 0.0f)) continue;
    const float uz = z / len;
    const uint32_t band = uz < -0.5f ? 0u : uz < 0.0f ? 1u : uz < 0.5f ? 2u : 3u;
    const float ax = x < 0.0f ? -x : x;
    const float ay = y < 0.0f ? -y : y;
    const uint32_t quadrant = (x < 0.0f ? 1u : 0u) * 2u + (y < 0.0f ? 1u : 0u);
    const uint32_t sector = quadrant * 2u + (ay > ax ? 1u : 0u);
    cells |= 1u << (band * 8u + sector);
  }
  cells_ = cells;
}

float CoverageMeter::coverage() const {
  uint32_t hit = 0;
  for (uint32_t c = cells_; c != 0; c &= c - 1) ++hit;
  return static_cast<float>(hit) / static_cast<float>(kCoverageCells);
}

}  // namespace ahrs::app
