#include "scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "ahrs/core/fitness.hpp"
#include "ahrs/error.hpp"

namespace ahrs::bench {

Scenario make_scenario(const sim::VehicleSettings& s) {
  Scenario sc;
  sc.settings = s;
  sim::VehicleSim gen;
  if (gen.start(s) != core::Status::ok)
    throw ahrs::Error(ahrs::Fault::usage, "invalid vehicle settings");
  hostcal::Recording& r = sc.recording;
  r.source = "vehicle(envelope " + std::to_string(s.envelope_deg) + ", seed " +
             std::to_string(s.seed) + ")";
  r.header_line = 1;
  r.has_acc = true;
  sim::VehicleSample v{};
  while (gen.next(v)) {
    r.mag.push_back({v.mag[0], v.mag[1], v.mag[2]});
    r.acc.push_back({v.acc[0], v.acc[1], v.acc[2]});
    r.line.push_back(static_cast<uint32_t>(r.mag.size()) + 1);
  }
  sc.info = hostcal::to_dataset(r, *sc.data);
  sc.norm = hostcal::normalise(*sc.data, sc.info, std::nullopt, r);
  sc.normalised = hostcal::normalised_samples(*sc.data, sc.norm);
  std::vector<core::Vec3f> g(sc.data->count);
  core::dataset_gravity(*sc.data, kAccelTolerance, g.data());
  for (const core::Vec3f& d : g) sc.gravity.push_back({d.x, d.y, d.z});
  return sc;
}

est::Genes9 true_genes(const Scenario& sc) {
  const sim::Distortion& d = sc.settings.distortion;
  const double unit = sc.info.mag_unit, scale = sc.norm.scale;
  const double alpha = d.scale / (unit * scale);
  double m[3][3] = {};  // I + K, lower triangular
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j <= i; ++j) m[i][j] = (i == j ? 1.0 : 0.0) + d.K[i][j];
  double a[3][3] = {};  // (I + K)⁻¹/α by forward substitution, column by column
  for (int c = 0; c < 3; ++c)
    for (int i = c; i < 3; ++i) {
      double v = i == c ? 1.0 : 0.0;
      for (int j = c; j < i; ++j) v -= m[i][j] * a[j][c];
      a[i][c] = v / m[i][i];
    }
  for (auto& row : a)
    for (double& v : row) v /= alpha;
  double beta[3];
  for (int i = 0; i < 3; ++i) beta[i] = (d.bias[i] / unit - sc.norm.centre[i]) / scale;
  est::Genes9 g{};
  for (int i = 0; i < 3; ++i) {
    g[i] = 0;
    for (int j = 0; j <= i; ++j) g[i] += a[i][j] * beta[j];
  }
  g[3] = 1.0 - a[0][0];
  g[4] = -a[1][0];
  g[5] = 1.0 - a[1][1];
  g[6] = -a[2][0];
  g[7] = -a[2][1];
  g[8] = 1.0 - a[2][2];
  return g;
}

namespace {

HeadingError heading_grid(const Scenario& sc, const est::Genes9& genes, double e_deg,
                          bool level_only) {
  constexpr double kRad = std::numbers::pi / 180.0;
  const double e = e_deg * kRad;
  const double tilts[5] = {-e, -e / 2, 0.0, e / 2, e};
  HeadingError out;
  double sq = 0, level_sq = 0;
  int count = 0, level_count = 0;
  for (int p = 0; p < 5; ++p)
    for (int q = 0; q < 5; ++q) {
      if (level_only && (p != 2 || q != 2)) continue;
      for (int k = 0; k < 72; ++k) {
        const sim::Attitude a{k * 5.0 * kRad, tilts[p], tilts[q]};
        double mag[3], grav[3];
        sim::reading(sc.settings, a, mag, grav);
        const est::Vec3d n =
            hostcal::normalise_input({mag[0], mag[1], mag[2]}, sc.norm, sc.info.mag_unit);
        const est::Vec3d x = est::correct(genes, n);
        const double b[3] = {x[0], x[1], x[2]};
        const double err =
            std::abs(sim::heading_error(a.heading, sim::heading_of(b, a.pitch, a.roll))) / kRad;
        sq += err * err;
        if (p == 2 && q == 2) {
          level_sq += err * err;
          ++level_count;
        }
        out.max_deg = std::max(out.max_deg, err);
        ++count;
      }
    }
  out.rms_deg = std::sqrt(sq / count);
  out.level_rms_deg = std::sqrt(level_sq / level_count);
  return out;
}

}  // namespace

HeadingError heading_error(const Scenario& sc, const est::Genes9& genes, bool level_only) {
  return heading_grid(sc, genes, std::min(sc.settings.envelope_deg, 60.0), level_only);
}

HeadingError heading_error_at_tilt(const Scenario& sc, const est::Genes9& genes, double tilt_deg) {
  return heading_grid(sc, genes, tilt_deg, false);
}

}  // namespace ahrs::bench
