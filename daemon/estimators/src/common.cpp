#include "common.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace ahrs::est {
namespace detail {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string check_samples(std::span<const Vec3d> samples, std::size_t minimum) {
  if (samples.size() < minimum)
    return "too few samples: " + std::to_string(samples.size()) + " given, at least " +
           std::to_string(minimum) + " needed";
  for (std::size_t i = 0; i < samples.size(); ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(samples[i][j]))
        return "sample " + std::to_string(i) + " axis " + std::to_string(j) + " is not finite";
  return {};
}

void summarise(Fit& fit, std::span<const Vec3d> samples) {
  double sse = 0, sum_abs = 0;
  for (const Vec3d& n : samples) {
    const Vec3d c = correct(fit.genes, n);
    const double r = 1.0 - std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    sse += r * r;
    sum_abs += std::abs(r);
  }
  const double count = static_cast<double>(samples.size());
  fit.sse = sse;
  fit.rms = samples.empty() ? 0.0 : std::sqrt(sse / count);
  fit.mean_abs = samples.empty() ? 0.0 : sum_abs / count;
}

}  // namespace detail

Vec3d correct(const Genes9& s, const Vec3d& n) {
  return Vec3d{(1.0 - s[3]) * n[0] - s[0],
               (-s[4] * n[0] + (1.0 - s[5]) * n[1]) - s[1],
               ((-s[6] * n[0] - s[7] * n[1]) + (1.0 - s[8]) * n[2]) - s[2]};
}

namespace {

// Circular spread of directions, 1 - |mean of unit vectors| (0 when all are parallel), as in the
// core's check_solution.
struct Spread {
  double x = 0, y = 0, z = 0;
  std::size_t n = 0;
  void add(const Vec3d& v) {
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(len > 1e-6)) return;
    x += v[0] / len;
    y += v[1] / len;
    z += v[2] / len;
    ++n;
  }
  double value() const {
    return n == 0 ? 0.0 : 1.0 - std::sqrt(x * x + y * y + z * z) / static_cast<double>(n);
  }
};

}  // namespace

// Same guards and thresholds as ahrs::core::check_solution, so a solution the estimators accept
// is one the GA's checks would accept too.
std::string check_genes(const Genes9& g, std::span<const Vec3d> samples) {
  for (double v : g)
    if (!std::isfinite(v)) return "the solution is not finite";
  const double diag[3] = {1.0 - g[3], 1.0 - g[5], 1.0 - g[8]};
  static const char* const names[3] = {"1 - k00", "1 - k11", "1 - k22"};
  for (int i = 0; i < 3; ++i)
    if (!(diag[i] > 0.0))
      return std::string("mirror solution: ") + names[i] + " = " + detail::num(diag[i]) +
             " is not positive (the field would be reversed)";
  // det(I - K) is the product of the diagonal of the triangular matrix.
  for (int i = 0; i < 3; ++i)
    if (diag[i] < 0.05)
      return std::string("degenerate solution: ") + names[i] + " = " + detail::num(diag[i]) +
             " makes I - K nearly singular";
  Spread raw, corrected;
  for (const Vec3d& n : samples) {
    raw.add(n);
    corrected.add(correct(g, n));
  }
  if (corrected.value() < 0.25 * raw.value())
    return "degenerate solution: the corrected samples collapse towards one direction";
  return {};
}

}  // namespace ahrs::est
