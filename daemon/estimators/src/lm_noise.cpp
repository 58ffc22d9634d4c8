// The noise terms of lm.cpp's noise-aware and noise-weighted fits.
//
// Noise-aware fit (LmOptions::noise_aware). A sample y = m + ν with ν ~ N(0, σ²I) gives e = e0 + δ,
// δ = A·ν ~ N(0, σ²P), P = AAᵀ. To second order in σ, with u = e/ρ: E[(1 - |e|)²] = (1 - ρ0)² +
// σ²·(uᵀPu - (1 - ρ0)(tr P - uᵀPu)/ρ0), E[c] = c0 + σ²·b,  b = ½·tr(∇²c·P) = (-2ĝᵀPu - c·tr P +
// 3c·uᵀPu)/(2ρ²), Var c = σ²·wᵀPw,   w = (ĝ - c·u)/ρ, so E[Σ(c - c̄)²] = Σ(c0 + σ²b - mean)² + (1 -
// 1/n_g)·σ²·Σ wᵀPw. Both noise terms depend on A: F's minimum moves by O(σ²) towards genes that
// shrink A along the directions these weigh, and with a small tilt envelope that is where F is
// flattest (Δx2, k22, k00, k11: measured in bench/README, "The accelerometer term on a vehicle that
// cannot tumble"). Minimising F + Q, Q = -(the σ² terms above, each evaluated at the noisy e, which
// changes them only at O(σ⁴)) and c replaced by c - σ²b, removes the O(σ²) bias (adjusted least
// squares in the sense of Kukush, Markovsky and Van Huffel). Q is a small smooth function of the
// genes: its gradient is taken by central differences and its Hessian left out of the Gauss-Newton
// matrix (that costs a few iterations, not accuracy: the fixed point is where the full gradient
// vanishes). σ² is estimated from the magnitude residual at the fit: E[r²] = σ²·uᵀPu + O(σ⁴), so σ²
// = Σr²/Σ uᵀPu · n/(n - p); model error not in the noise model inflates it.
//
// Noise-weighted fit (LmOptions::noise_weighted), needing no σ: each residual is divided by its
// own noise variance up to the common σ², r²/uᵀPu and (c - m)²/wᵀPw (m the weighted mean of c),
// so every sample's expected noise share is σ² whatever the genes, and the A-dependent pull of
// the noise is gone (the curvature terms of the expansion above remain). The dip part is scaled
// by the constant 1 - ref², ref the mean dip cosine at the identity, so that λ weighs it about
// as in F (wᵀPw ≈ 1 - c² near the identity). Minimised the same way: F_w - F is the smooth extra
// term, with F_w's own Gauss-Newton matrix (weights held at the current genes).
#include "lm_noise.hpp"

#include <cmath>

namespace ahrs::est::lm {
namespace {

// P = AAᵀ, A = I - K (lower triangular).
Eigen::Matrix3d noise_shape(const Genes9& s) {
  Eigen::Matrix3d a;
  a << 1.0 - s[3], 0, 0, -s[4], 1.0 - s[5], 0, -s[6], -s[7], 1.0 - s[8];
  return a * a.transpose();
}

}  // namespace

// Q of the comment above: minus the expected contribution of noise σ² = p.noise_var to F.
double noise_correction(const Genes9& genes, const Problem& p) {
  const Eigen::Matrix3d pm = noise_shape(genes);
  const double tr = pm.trace();
  const bool dip = p.dip() && p.correct_dip;
  double mag = 0, sv = 0, sb = 0, sbb = 0, sc = 0, scb = 0;
  std::size_t ng = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const Vec3d e = correct(genes, p.samples[i]);
    const Eigen::Vector3d ev(e[0], e[1], e[2]);
    const double rho = ev.norm();
    if (!(rho > 0.0)) continue;
    const Eigen::Vector3d u = ev / rho, pu = pm * u;
    const double upu = u.dot(pu);
    mag += upu - (1.0 - rho) * (tr - upu) / rho;
    if (!dip || !has_direction(p.gravity[i])) continue;
    const Eigen::Vector3d g(p.gravity[i][0], p.gravity[i][1], p.gravity[i][2]);
    const double c = g.dot(u);
    const Eigen::Vector3d w = (g - c * u) / rho;
    const double b = (-2.0 * g.dot(pu) - c * tr + 3.0 * c * upu) / (2.0 * rho * rho);
    sv += w.dot(pm * w);
    sb += b;
    sbb += b * b;
    sc += c;
    scb += c * b;
    ++ng;
  }
  const double var = p.noise_var;
  double q = p.correct_magnitude ? -var * mag : 0.0;
  if (ng > 0) {
    const double n = static_cast<double>(ng);
    // Σ(c - σ²b - mean)² - Σ(c - c̄)², then minus the expected variance.
    q += p.weight * (-2.0 * var * (scb - sc * sb / n) + var * var * (sbb - sb * sb / n) -
                     var * (1.0 - 1.0 / n) * sv);
  }
  return q;
}

// σ² from the magnitude residual (header comment), p the number of fitted genes.
double estimate_noise_var(const Genes9& genes, std::span<const Vec3d> samples, std::size_t p) {
  const Eigen::Matrix3d pm = noise_shape(genes);
  double sse = 0, weight = 0;
  for (const Vec3d& n : samples) {
    const Vec3d e = correct(genes, n);
    const Eigen::Vector3d ev(e[0], e[1], e[2]);
    const double rho = ev.norm();
    if (!(rho > 0.0)) continue;
    const Eigen::Vector3d u = ev / rho;
    sse += (1.0 - rho) * (1.0 - rho);
    weight += u.dot(pm * u);
  }
  const double n = static_cast<double>(samples.size());
  return weight > 0.0 && n > static_cast<double>(p) ? sse / weight * n / (n - static_cast<double>(p))
                                                    : 0.0;
}

// F_w of the comment above.
double weighted_f(const Genes9& genes, const Problem& p) {
  Eigen::Matrix3d a;
  a << 1.0 - genes[3], 0, 0, -genes[4], 1.0 - genes[5], 0, -genes[6], -genes[7], 1.0 - genes[8];
  const Eigen::Matrix3d at = a.transpose();
  double mag = 0, t0 = 0, t1 = 0, t2 = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const Vec3d e = correct(genes, p.samples[i]);
    const Eigen::Vector3d ev(e[0], e[1], e[2]);
    const double rho = ev.norm();
    if (!(rho > 0.0)) continue;
    const Eigen::Vector3d u = ev / rho;
    mag += (1.0 - rho) * (1.0 - rho) / (at * u).squaredNorm();
    if (!p.dip() || !has_direction(p.gravity[i])) continue;
    const Eigen::Vector3d g(p.gravity[i][0], p.gravity[i][1], p.gravity[i][2]);
    const double c = g.dot(u);
    const double v = (at * ((g - c * u) / rho)).squaredNorm();
    if (!(v > 0.0)) continue;
    const double d = c - p.ref;
    t0 += 1.0 / v;
    t1 += d / v;
    t2 += d * d / v;
  }
  return mag + (t0 > 0.0 ? p.weight * p.dip_scale * (t2 - t1 * t1 / t0) : 0.0);
}

// Weights held: the ∂(1/q) and ∂m parts are left out, as Gauss-Newton leaves out the residuals'
// second derivatives (lm_noise.hpp says why F's matrix would not do).
Mat9 weighted_hessian(const Genes9& genes, const Problem& p) {
  Eigen::Matrix3d a;
  a << 1.0 - genes[3], 0, 0, -genes[4], 1.0 - genes[5], 0, -genes[6], -genes[7], 1.0 - genes[8];
  const Eigen::Matrix3d at = a.transpose();
  Mat9 h = Mat9::Zero(), h2 = Mat9::Zero();
  Vec9 g1 = Vec9::Zero();
  double t0 = 0;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const Vec3d& n = p.samples[i];
    const Vec3d e = correct(genes, n);
    const Eigen::Vector3d ev(e[0], e[1], e[2]);
    const double rho = ev.norm();
    if (!(rho > 0.0)) continue;
    const Eigen::Vector3d u = ev / rho;
    Vec9 j;
    j << u[0], u[1], u[2], u[0] * n[0], u[1] * n[0], u[1] * n[1], u[2] * n[0], u[2] * n[1],
        u[2] * n[2];
    h.selfadjointView<Eigen::Lower>().rankUpdate(j, 1.0 / (at * u).squaredNorm());
    if (!p.dip() || !has_direction(p.gravity[i])) continue;
    const Eigen::Vector3d g(p.gravity[i][0], p.gravity[i][1], p.gravity[i][2]);
    const double c = g.dot(u);
    const Eigen::Vector3d w = (g - c * u) / rho;
    const double v = (at * w).squaredNorm();
    if (!(v > 0.0)) continue;
    Vec9 dc;
    dc << -w[0], -w[1], -w[2], -w[0] * n[0], -w[1] * n[0], -w[1] * n[1], -w[2] * n[0],
        -w[2] * n[1], -w[2] * n[2];
    h2.selfadjointView<Eigen::Lower>().rankUpdate(dc, 1.0 / v);
    g1 += dc / v;
    t0 += 1.0 / v;
  }
  h = h.selfadjointView<Eigen::Lower>();
  if (t0 > 0.0) {
    h2 = h2.selfadjointView<Eigen::Lower>();
    h += p.weight * p.dip_scale * (h2 - g1 * g1.transpose() / t0);
  }
  return h;
}


}  // namespace ahrs::est::lm
