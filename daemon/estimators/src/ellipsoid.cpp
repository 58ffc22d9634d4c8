// Closed-form ellipsoid fit, the Levenberg-Marquardt start.
//
// 1. General quadric  nᵀM·n + 2pᵀn + q = 0  (10 coefficients) by algebraic least squares: the
//    coefficient vector of unit length minimising Σ(row·θ)², i.e. the eigenvector of the 10x10
//    scatter matrix with the smallest eigenvalue. The samples are normalised (near a unit sphere
//    round the origin), which keeps this well conditioned.
// 2. Real ellipsoid check: M definite (its sign is free, so both definite signs are accepted),
//    centre c = -M⁻¹p, and r = cᵀMc - q of the same sign, so (n - c)ᵀ(M/r)(n - c) = 1.
// 3. The model wants |A·n - b| = 1 with A = I - K lower-triangular: |A(n - c)|² = 1 means
//    AᵀA = M/r and b = A·c. AᵀA with A lower-triangular is a "reversed" Cholesky factorisation;
//    with J the exchange matrix, Cholesky J(M/r)J = L·Lᵀ gives M/r = (JLJ)(JLJ)ᵀ where JLJ is
//    upper-triangular, so A = (JLJ)ᵀ, with a positive diagonal like L. Any rotation R·A fits the
//    ellipsoid equally well; the triangular form with a positive diagonal is the one unique
//    representative, and it is the one the model and the GA's mirror guard use.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace ahrs::est {

Fit fit_ellipsoid(std::span<const Vec3d> samples) {
  Fit fit;
  if (auto e = detail::check_samples(samples, 9); !e.empty()) {
    fit.error = Error(Fault::input, e);
    return fit;
  }
  using Vec10 = Eigen::Matrix<double, 10, 1>;
  Eigen::Matrix<double, 10, 10> scatter = Eigen::Matrix<double, 10, 10>::Zero();
  for (const Vec3d& n : samples) {
    const double x = n[0], y = n[1], z = n[2];
    Vec10 row;
    row << x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z, 1.0;
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  scatter = scatter.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> eig(scatter);
  if (eig.info() != Eigen::Success) {
    fit.error = Error(Fault::failed, "the eigen-decomposition of the quadric fit failed");
    return fit;
  }
  const Vec10 th = eig.eigenvectors().col(0);  // eigenvalues ascend
  Eigen::Matrix3d m;
  m << th[0], th[3], th[4], th[3], th[1], th[5], th[4], th[5], th[2];
  const Eigen::Vector3d p(th[6], th[7], th[8]);
  const double q = th[9];
  const Eigen::Vector3d mev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
  const double sign = mev[2] < 0.0 ? -1.0 : 1.0;
  // A definite M whose smallest eigenvalue is negligible against the largest is a cylinder or a
  // plane pair for practical purposes.
  if (!(sign * mev[0] > 0.0 && sign * mev[2] > 0.0) ||
      std::min(std::abs(mev[0]), std::abs(mev[2])) < 1e-9 * mev.cwiseAbs().maxCoeff()) {
    fit.error = Error(Fault::failed, "the fitted quadric is not an ellipsoid (shape eigenvalues " +
                                         detail::num(mev[0]) + ", " + detail::num(mev[1]) + ", " +
                                         detail::num(mev[2]) +
                                         "): the samples do not cover enough of the sphere");
    return fit;
  }
  const Eigen::Vector3d c = -m.ldlt().solve(p);
  const double r = c.dot(m * c) - q;
  if (!(sign * r > 0.0)) {
    fit.error =
        Error(Fault::failed, "the fitted quadric is an imaginary ellipsoid (no real points)");
    return fit;
  }
  const Eigen::Matrix3d shape = m / r;
  const Eigen::Matrix3d j = Eigen::Matrix3d::Identity().rowwise().reverse();
  const Eigen::LLT<Eigen::Matrix3d> llt(j * shape * j);
  if (llt.info() != Eigen::Success) {
    fit.error = Error(Fault::failed, "the shape matrix is not positive definite");
    return fit;
  }
  const Eigen::Matrix3d l = llt.matrixL();
  const Eigen::Matrix3d a = (j * l * j).transpose();
  const Eigen::Vector3d b = a * c;
  fit.genes = Genes9{b[0],           b[1],     b[2],     1.0 - a(0, 0), -a(1, 0),
                     1.0 - a(1, 1),  -a(2, 0), -a(2, 1), 1.0 - a(2, 2)};
  for (double g : fit.genes)
    if (!std::isfinite(g)) {
      fit.genes = Genes9{};
      fit.error = Error(Fault::failed, "the solution is not finite");
      return fit;
    }
  fit.iterations = 1;
  detail::summarise(fit, samples);
  if (auto e = check_genes(fit.genes, samples); !e.empty()) fit.error = Error(Fault::failed, e);
  return fit;
}

}  // namespace ahrs::est
