// The live coverage measure: share of 32 equal-area cells of field directions seen, around a
// running sphere-fit centre (so a partial manoeuvre far from the origin is judged right).
#include <gtest/gtest.h>

#include <cmath>

#include "ahrs/app/coverage.hpp"
#include "scripts.hpp"

using ahrs::app::CoverageMeter;

namespace {

// Points on a sphere of radius 500 counts around `centre`, with z = cos(polar angle) from
// z_hi down to z_lo (a cap or band), spread in azimuth by the golden angle.
void fill(ahrs::core::Dataset& d, CoverageMeter& m, double z_hi, double z_lo, const double c[3],
          uint32_t n = 2000) {
  d.count = 0;
  m.reset();
  for (uint32_t i = 0; i < n; ++i) {
    const double z = z_hi - (z_hi - z_lo) * (i + 0.5) / n;
    const double rho = std::sqrt(1 - z * z);
    const double phi = i * fw_test::kPi * (3 - std::sqrt(5.0));
    const double v[3] = {rho * std::cos(phi), rho * std::sin(phi), z};
    for (int a = 0; a < 3; ++a) d.samples[i].mag[a] = fw_test::clamp16(c[a] + 500 * v[a]);
    m.add(d.samples[i].mag);
    ++d.count;
  }
  m.refresh(d);
}

}  // namespace

TEST(FirmwareCoverage, FullSphereCapAndHemisphere) {
  static ahrs::core::Dataset d;
  CoverageMeter m;
  const double far[3] = {-3000, 1200, 2500};  // hard iron ~8 field radii away
  fill(d, m, 1.0, -1.0, far);
  EXPECT_FLOAT_EQ(m.coverage(), 1.0f);
  fill(d, m, 1.0, 0.05, far);  // upper hemisphere (clear of the z = 0 cell border): 16 cells
  EXPECT_FLOAT_EQ(m.coverage(), 0.5f);
  fill(d, m, 1.0, 0.55, far);  // a polar cap: the top band only
  EXPECT_FLOAT_EQ(m.coverage(), 0.25f);
  // Too few samples for a centre: nothing is claimed.
  fill(d, m, 1.0, -1.0, far, 3);
  EXPECT_EQ(m.coverage(), 0.0f);
}

TEST(FirmwareCoverage, CoplanarSamplesClaimNothing) {
  static ahrs::core::Dataset d;
  CoverageMeter m;
  d.count = 0;
  for (uint32_t i = 0; i < 500; ++i) {
    const double a = i * 0.05;
    const int16_t mag[3] = {fw_test::clamp16(500 * std::cos(a)), fw_test::clamp16(500 * std::sin(a)), 40};
    for (int k = 0; k < 3; ++k) d.samples[i].mag[k] = mag[k];
    m.add(mag);
    ++d.count;
  }
  m.refresh(d);
  EXPECT_EQ(m.coverage(), 0.0f);  // a circle does not determine a sphere
}
