// The offset-first symmetric form of a lower-triangular correction (export.hpp).
#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "ahrs/export/export.hpp"

namespace ahrs::exportcal {
namespace {

Eigen::Matrix3d to_eigen(const Mat3d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m[r][c];
  return e;
}

Mat3d from_eigen(const Eigen::Matrix3d& e) {
  Mat3d m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = e(r, c);
  return m;
}

Vec3d from_eigen(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }

}  // namespace

SymmetricForm symmetric_form(const Calibration& cal) {
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - to_eigen(cal.K);
  const double det = A.determinant();
  if (!(det > 0.0) || !std::isfinite(det))
    throw Error(Fault::input,
                "the calibration's I - K is singular or mirrors the frame "
                "(determinant " +
                    std::to_string(det) + ")");
  const Eigen::Vector3d bias(cal.bias[0], cal.bias[1], cal.bias[2]);
  SymmetricForm s;
  // A·D - bias = A·(D - o): the offset form is exact.
  const Eigen::Vector3d o = A.partialPivLu().solve(bias);
  s.offset_units = from_eigen(o);
  const double g = cal.gauss_per_unit > 0.0 ? cal.gauss_per_unit : 1.0;
  s.offset_gauss = from_eigen(Eigen::Vector3d(o * g));
  // W = A / det^(1/3) acts on D in gauss: W·(D_g - o_g) = (g / det^(1/3))·c.
  const double cbrt = std::cbrt(det);
  const Eigen::Matrix3d W = A / cbrt;
  s.scale = g / cbrt;
  // Polar decomposition from the SVD W = U·Σ·Vᵀ: R = U·Vᵀ, S = V·Σ·Vᵀ. det W = 1 > 0, so R is
  // a proper rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(W, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  Eigen::Matrix3d S = svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
  S = 0.5 * (S + S.transpose());  // exactly symmetric, as the parameter files store it
  s.S = from_eigen(S);
  s.R = from_eigen(R);
  const Eigen::AngleAxisd aa(R);
  s.rotation_deg = aa.angle() * 180.0 / std::numbers::pi;
  s.axis = aa.angle() > 0.0 ? from_eigen(Eigen::Vector3d(aa.axis())) : Vec3d{0, 0, 0};
  return s;
}

}  // namespace ahrs::exportcal

namespace ahrs::exportcal {

Calibration calibration_from_json(const nlohmann::json& j) {
  auto number = [](const nlohmann::json& v, const std::string& where) {
    if (v.is_null())
      throw Error(Fault::input, where +
                                    " is not calibrated (the reduced yaw-only model): "
                                    "an export needs the full model");
    if (!v.is_number()) throw Error(Fault::input, where + " is not a number");
    return v.get<double>();
  };
  if (!j.is_object() || !j.contains("K") || !j.contains("bias") || !j["K"].is_array() ||
      j["K"].size() != 3 || !j["bias"].is_array() || j["bias"].size() != 3)
    throw Error(Fault::input, "the result has no K [3][3] and bias [3]");
  Calibration c;
  for (std::size_t r = 0; r < 3; ++r) {
    const nlohmann::json& row = j["K"][r];
    if (!row.is_array() || row.size() != 3)
      throw Error(Fault::input, "K row " + std::to_string(r) + " is not 3 numbers");
    for (std::size_t col = 0; col < 3; ++col)
      c.K[r][col] = number(row[col], "K[" + std::to_string(r) + "][" + std::to_string(col) + "]");
    c.bias[r] = number(j["bias"][r], "bias[" + std::to_string(r) + "]");
  }
  return c;
}

}  // namespace ahrs::exportcal
