#include "ahrs/estimators/yaw_vertical.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>

namespace ahrs::est {
namespace {

constexpr int kFitted[3] = {2, 6, 7};  // Δx2, k20, k21
constexpr int kMaxIterations = 50;

// Residual of one sample and its derivatives by the three fitted genes. X_z = -k20 n_x - k21 n_y
// + (1 - k22) n_z - Δx2, so ∂X/∂Δx2 = -e_z, ∂X/∂k20 = -n_x e_z, ∂X/∂k21 = -n_y e_z.
double residual(const Genes9& g, const Vec3d& n, const Vec3d& grav, double sin_i,
                Eigen::Vector3d& d) {
  const Vec3d x = correct(g, n);
  const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  const double dot = x[0] * grav[0] + x[1] * grav[1] + x[2] * grav[2];
  const double c = dot / len;
  // ∂c/∂X_z = g_z/|X| - dot·X_z/|X|³
  const double dc_dz = grav[2] / len - dot * x[2] / (len * len * len);
  d = Eigen::Vector3d(-1.0, -n[0], -n[1]) * dc_dz;
  return c - sin_i;
}

}  // namespace

YawVerticalFit fit_yaw_vertical(std::span<const Vec3d> normalised, std::span<const Vec3d> gravity,
                                const Genes9& horizontal, double inclination_deg) {
  YawVerticalFit out;
  out.genes = horizontal;
  if (gravity.size() != normalised.size()) {
    out.error = Error(Fault::input, "one gravity direction per sample needed");
    return out;
  }
  if (!(std::fabs(inclination_deg) < 89.0)) {
    out.error = Error(Fault::input, "the inclination must be within +-89 degrees");
    return out;
  }
  const double sin_i = std::sin(inclination_deg * 3.14159265358979323846 / 180.0);
  for (int j : kFitted) out.genes[j] = 0.0;
  out.genes[8] = 0.0;
  for (const Vec3d& g : gravity)
    if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0) ++out.samples;
  if (out.samples < 9) {
    out.error = Error(Fault::input, "fewer than 9 samples with an accelerometer reading near 1 g");
    return out;
  }
  // Gauss-Newton with step halving (as the board's core::fit_vertical): a pass that lowers the
  // misfit is accepted and gives the next step; one that does not halves the step from the
  // accepted genes (the dip saturates towards the vertical, so a full step from a start far off
  // overshoots).
  Genes9 best = out.genes;
  double best_sse = 0.0;
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  bool converged = false;
  for (int it = 0; it < kMaxIterations && !converged; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    double sse = 0.0;
    for (std::size_t i = 0; i < normalised.size(); ++i) {
      const Vec3d& g = gravity[i];
      if (g[0] == 0.0 && g[1] == 0.0 && g[2] == 0.0) continue;
      Eigen::Vector3d d;
      const double r = residual(out.genes, normalised[i], g, sin_i, d);
      jtj += d * d.transpose();
      jtr += d * r;
      sse += r * r;
    }
    out.iterations = it + 1;
    if (it == 0 || sse < best_sse) {
      best = out.genes;
      best_sse = sse;
      // A small damping keeps k20, k21 defined when the headings do not cover the circle.
      jtj.diagonal().array() += 1e-9 * (1.0 + jtj.diagonal().array());
      step = jtj.ldlt().solve(-jtr);
      if (!step.allFinite()) {
        out.error = Error(Fault::failed, "the vertical fit diverged");
        return out;
      }
    } else {
      step *= 0.5;
    }
    converged = step.norm() < 1e-12;
    out.genes = best;
    if (!converged)
      for (int k = 0; k < 3; ++k) out.genes[kFitted[k]] += step(k);
  }
  out.genes = best;
  if (!converged) {
    out.error =
        Error(Fault::failed,
              "the vertical fit did not converge (the dip does not settle the vertical axis)");
    return out;
  }
  const double sse = best_sse;
  // The dip's rms misfit, in degrees (c = sin dip, so δdip ≈ δc / cos I).
  out.dip_rms_deg = std::sqrt(sse / out.samples) / std::cos(std::asin(sin_i)) * 180.0 /
                    3.14159265358979323846;
  return out;
}

namespace {

constexpr int kJoint = 8;  // Δx0 Δx1 Δx2 k00 k10 k11 k20 k21 (paper order; k22 stays 0)
using Vec8 = Eigen::Matrix<double, kJoint, 1>;
using Mat8 = Eigen::Matrix<double, kJoint, kJoint>;

// ∂X/∂gene for the eight genes: X = (I - K)·n - Δx, so each gene moves one component of X, by
// -1 (the Δx) or by minus a component of n (the k).
struct Partial {
  int axis;
  double value;
};
std::array<Partial, kJoint> partials(const Vec3d& n) {
  return {{{0, -1.0}, {1, -1.0}, {2, -1.0}, {0, -n[0]}, {1, -n[0]}, {1, -n[1]}, {2, -n[0]},
           {2, -n[1]}}};
}

// The sums of one Gauss-Newton pass at g: JᵀJ, Jᵀr, the misfit and the dip's share of it.
struct JointSums {
  Mat8 jtj = Mat8::Zero();
  Vec8 jtr = Vec8::Zero();
  double sse = 0.0;
  double dip_sse = 0.0;
};

JointSums joint_sums(const Genes9& g, std::span<const Vec3d> normalised,
                     std::span<const Vec3d> gravity, double sin_i, double weight) {
  JointSums s;
  const double w = std::sqrt(weight);
  for (std::size_t i = 0; i < normalised.size(); ++i) {
    const Vec3d x = correct(g, normalised[i]);
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const auto p = partials(normalised[i]);
    Vec8 row;
    for (int k = 0; k < kJoint; ++k) row(k) = -x[p[k].axis] / len * p[k].value;  // ∂(1 - |X|)
    const double r = 1.0 - len;
    s.jtj += row * row.transpose();
    s.jtr += row * r;
    s.sse += r * r;
    const Vec3d& gr = gravity[i];
    if (gr[0] == 0.0 && gr[1] == 0.0 && gr[2] == 0.0) continue;
    const double dot = x[0] * gr[0] + x[1] * gr[1] + x[2] * gr[2];
    const double d = w * (dot / len - sin_i);
    for (int k = 0; k < kJoint; ++k) {
      const int a = p[k].axis;  // ∂c/∂X_a = g_a/|X| - dot·X_a/|X|³
      row(k) = w * (gr[a] / len - dot * x[a] / (len * len * len)) * p[k].value;
    }
    s.jtj += row * row.transpose();
    s.jtr += row * d;
    s.sse += d * d;
    s.dip_sse += d * d / weight;
  }
  return s;
}

}  // namespace

YawVerticalFit fit_yaw_joint(std::span<const Vec3d> normalised, std::span<const Vec3d> gravity,
                             const Genes9& start, double inclination_deg, double dip_weight) {
  YawVerticalFit out;
  out.genes = start;
  out.genes[8] = 0.0;
  if (gravity.size() != normalised.size()) {
    out.error = Error(Fault::input, "one gravity direction per sample needed");
    return out;
  }
  if (!(std::fabs(inclination_deg) < 89.0)) {
    out.error = Error(Fault::input, "the inclination must be within +-89 degrees");
    return out;
  }
  if (!(dip_weight > 0.0 && dip_weight < 1e6)) {
    out.error = Error(Fault::input, "the dip weight must be above 0 and below 1e6");
    return out;
  }
  const double sin_i = std::sin(inclination_deg * 3.14159265358979323846 / 180.0);
  for (const Vec3d& g : gravity)
    if (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0) ++out.samples;
  if (out.samples < 9) {
    out.error = Error(Fault::input, "fewer than 9 samples with an accelerometer reading near 1 g");
    return out;
  }
  // Gauss-Newton with step halving, as fit_yaw_vertical.
  Genes9 best = out.genes;
  JointSums at_best;
  Vec8 step = Vec8::Zero();
  bool converged = false;
  for (int it = 0; it < kMaxIterations && !converged; ++it) {
    JointSums s = joint_sums(out.genes, normalised, gravity, sin_i, dip_weight);
    out.iterations = it + 1;
    if (it == 0 || s.sse < at_best.sse) {
      best = out.genes;
      at_best = s;
      s.jtj.diagonal().array() += 1e-9 * (1.0 + s.jtj.diagonal().array());
      step = s.jtj.ldlt().solve(-s.jtr);
      if (!step.allFinite()) {
        out.error = Error(Fault::failed, "the joint fit diverged");
        return out;
      }
    } else {
      step *= 0.5;
    }
    converged = step.norm() < 1e-12;
    out.genes = best;
    if (!converged)
      for (int k = 0; k < kJoint; ++k) out.genes[k] += step(k);
  }
  out.genes = best;
  if (!converged) {
    out.error = Error(Fault::failed, "the joint fit did not converge");
    return out;
  }
  out.dip_rms_deg = std::sqrt(at_best.dip_sse / out.samples) / std::cos(std::asin(sin_i)) *
                    180.0 / 3.14159265358979323846;
  return out;
}

}  // namespace ahrs::est
