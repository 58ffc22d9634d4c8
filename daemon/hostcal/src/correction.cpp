#include "ahrs/hostcal/correction.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "ahrs/core/fitness.hpp"

namespace ahrs::hostcal {
namespace {

Eigen::Matrix3d to_eigen(const Mat3d& m) {
  Eigen::Matrix3d e;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e(i, j) = m[i][j];
  return e;
}

Mat3d from_eigen(const Eigen::Matrix3d& e) {
  Mat3d m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = j > i ? 0.0 : e(i, j);  // exact zeros above
  return m;
}

Eigen::Vector3d centre_of(const core::Normalisation& n) {
  return {n.centre[0], n.centre[1], n.centre[2]};
}

}  // namespace

Correction genes_to_correction(const GeneVector& g) {
  Correction c;
  c.bias = {g[0], g[1], g[2]};
  c.K = {Vec3d{g[3], 0.0, 0.0}, Vec3d{g[4], g[5], 0.0}, Vec3d{g[6], g[7], g[8]}};
  return c;
}

GeneVector correction_to_genes(const Correction& c) {
  return {c.bias[0], c.bias[1], c.bias[2], c.K[0][0], c.K[1][0],
          c.K[1][1], c.K[2][0], c.K[2][1], c.K[2][2]};
}

Correction genes_to_input(const GeneVector& g, const core::Normalisation& n, double unit) {
  const Correction gc = genes_to_correction(g);
  const Eigen::Matrix3d a = Eigen::Matrix3d::Identity() - to_eigen(gc.K);
  const double s = n.scale;
  const Eigen::Vector3d bias = a * centre_of(n) / s + Eigen::Vector3d(gc.bias[0], gc.bias[1], gc.bias[2]);
  Correction out;
  out.K = from_eigen(Eigen::Matrix3d::Identity() - a / (s * unit));
  out.bias = {bias[0], bias[1], bias[2]};
  return out;
}

GeneVector input_to_genes(const Correction& c, const core::Normalisation& n, double unit) {
  const double s = n.scale;
  const Eigen::Matrix3d a = (Eigen::Matrix3d::Identity() - to_eigen(c.K)) * (s * unit);
  const Eigen::Vector3d dx = Eigen::Vector3d(c.bias[0], c.bias[1], c.bias[2]) - a * centre_of(n) / s;
  Correction g;
  g.K = from_eigen(Eigen::Matrix3d::Identity() - a);
  g.bias = {dx[0], dx[1], dx[2]};
  return correction_to_genes(g);
}

Vec3d apply_correction(const Correction& c, const Vec3d& d) {
  const Eigen::Vector3d v(d[0], d[1], d[2]);
  const Eigen::Vector3d r = v - to_eigen(c.K) * v - Eigen::Vector3d(c.bias[0], c.bias[1], c.bias[2]);
  return {r[0], r[1], r[2]};
}

Mat3d inverse_i_plus(const Mat3d& k) {
  const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() + to_eigen(k);
  // Lower-triangular: solve against the identity by forward substitution.
  return from_eigen(m.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity()));
}

std::optional<double> accelerometer_dip_deg(const GeneVector& g, const core::Dataset& data,
                                            const core::Normalisation& n, float accel_tolerance) {
  if (data.acc_scale <= 0.0f) return std::nullopt;
  core::Genes genes{};
  for (int i = 0; i < core::kGeneCount; ++i) genes.s[i] = static_cast<float>(g[i]);
  const core::FitnessSummary f = core::dataset_fitness(genes, data, n, 0.0f, accel_tolerance);
  if (f.dip_count == 0) return std::nullopt;
  const double sine = std::clamp(static_cast<double>(f.dip_mean), -1.0, 1.0);
  return std::asin(sine) * 180.0 / 3.14159265358979323846;
}

}  // namespace ahrs::hostcal
