#include "ahrs/app/coverage.hpp"

#include <math.h>

#include "ahrs/app/run_settings.hpp"
#include "ahrs/core/normalise.hpp"

namespace ahrs::app {

float coverage_figure(const ahrs::core::QualityFigures& f, uint32_t reasons) {
  if ((reasons & ahrs::core::gate_bit(ahrs::core::Gate::field_radius)) != 0) return 0.0f;
  const ahrs::core::Coverage& c = f.coverage;
  uint32_t fitted = 0, determined = 0;
  for (int i = 0; i < ahrs::core::kGeneCount; ++i) {
    if ((c.det.mask & (1u << i)) == 0) continue;
    ++fitted;
    if ((c.det.determined & (1u << i)) != 0) ++determined;
  }
  if (fitted == 0) return 0.0f;
  return c.share * static_cast<float>(determined) / static_cast<float>(fitted);
}

CoverageVerdict gate_coverage(const ahrs::core::Genes& g, uint16_t gene_mask,
                              const ahrs::core::Dataset& data, const ahrs::core::Normalisation& n,
                              const ahrs::core::GaSettings& s) {
  const ahrs::core::GateVerdict v = ahrs::core::check_coverage(
      g, gene_mask, data, n, board_gate_limits(), s.dip_weight, s.accel_tolerance);
  CoverageVerdict out;
  out.figure = coverage_figure(v.figures, v.reasons);
  const uint32_t judged = ahrs::core::gate_bit(ahrs::core::Gate::coverage) |
                          ahrs::core::gate_bit(ahrs::core::Gate::field_radius);
  out.passes = (v.reasons & judged) == 0;
  return out;
}

CoverageVerdict live_coverage(const ahrs::core::Dataset& data, float field_counts,
                              uint16_t gene_mask, const ahrs::core::GaSettings& s) {
  ahrs::core::Normalisation n;
  const ahrs::core::Status st = field_counts > 0.0f
                                    ? ahrs::core::normalise_with_field(data, field_counts, n)
                                    : ahrs::core::normalise_sphere_fit(data, n);
  if (st != ahrs::core::Status::ok) return CoverageVerdict{};
  ahrs::core::GaSettings run = s;
  const uint16_t mask = resolve_gene_mask(run, gene_mask, data, n);
  return gate_coverage(ahrs::core::Genes{}, mask, data, n, run);
}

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
    has_centre_ = false;
    return;
  }
  for (int i = 0; i < 3; ++i) centre_[i] = static_cast<float>(c[i]);
  has_centre_ = true;
  uint32_t cells = 0;
  for (uint32_t k = 0; k < data.count; ++k) {
    const int16_t* m = data.samples[k].mag;
    const float x = static_cast<float>(m[0] - c[0]);
    const float y = static_cast<float>(m[1] - c[1]);
    const float z = static_cast<float>(m[2] - c[2]);
    if (!(x * x + y * y + z * z > 0.0f)) continue;
    cells |= 1u << ahrs::core::coverage_cell(x, y, z);
  }
  cells_ = cells;
}

float CoverageMeter::coverage() const { return ahrs::core::coverage_share(cells_); }

bool CoverageMeter::far_from_kept(const int16_t mag[3], const ahrs::core::Dataset& data,
                                  float cos_min) const {
  if (!has_centre_) return true;
  const float u[3] = {static_cast<float>(mag[0]) - centre_[0],
                      static_cast<float>(mag[1]) - centre_[1],
                      static_cast<float>(mag[2]) - centre_[2]};
  const float uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  if (!(uu > 0.0f)) return false;  // on the centre: no direction at all
  // angle(u, v) < θ  ⇔  u·v > cos θ·|u||v|  ⇔  u·v > 0 and (u·v)² > cos²θ·|u|²|v|² (θ < 90°).
  const float c2 = cos_min * cos_min * uu;
  for (uint32_t k = 0; k < data.count; ++k) {
    const int16_t* m = data.samples[k].mag;
    const float v[3] = {static_cast<float>(m[0]) - centre_[0], static_cast<float>(m[1]) - centre_[1],
                        static_cast<float>(m[2]) - centre_[2]};
    const float dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    if (dot <= 0.0f) continue;
    const float vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if (dot * dot > c2 * vv) return false;
  }
  return true;
}

}  // namespace ahrs::app
