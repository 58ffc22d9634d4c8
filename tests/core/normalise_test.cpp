#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>

#include "ahrs/core/normalise.hpp"
#include "ahrs/core/pcg32.hpp"
#include "paper_data.hpp"

using namespace ahrs::core;

namespace {
// Samples on a sphere of radius r around c, in counts, optionally limited to a cap of the sphere.
std::unique_ptr<Dataset> sphere(double r, const double c[3], uint32_t n, double min_z = -1.0) {
  auto d = std::make_unique<Dataset>();
  Pcg32 rng(9, 9);
  d->count = 0;
  while (d->count < n) {
    double x[3] = {rng.symmetric(), rng.symmetric(), rng.symmetric()};
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    if (len < 0.1 || len > 1.0) continue;
    for (double& v : x) v /= len;
    if (x[2] < min_z) continue;
    for (int j = 0; j < 3; ++j)
      d->samples[d->count].mag[j] = static_cast<int16_t>(std::lround(c[j] + r * x[j]));
    ++d->count;
  }
  return d;
}
}  // namespace

TEST(Normalise, SphereFitRecoversCentreAndRadius) {
  const double c[3] = {1200, -800, 300};
  auto d = sphere(9000, c, 2000);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d, n), Status::ok);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(n.centre[j], c[j], 2.0);
  EXPECT_NEAR(n.scale, 9000, 2.0);
}

TEST(Normalise, SphereFitHoldsOnACapWhereTheMeanIsFarOff) {
  // Only directions with z > 0.3: the data mean is nowhere near the centre, the fit still is.
  const double c[3] = {-500, 400, 100};
  auto d = sphere(5000, c, 1500, 0.3);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d, n), Status::ok);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(n.centre[j], c[j], 3.0);
  EXPECT_NEAR(n.scale, 5000, 3.0);
}

TEST(Normalise, GivenFieldSetsTheScale) {
  const double c[3] = {0, 0, 0};
  auto d = sphere(2000, c, 500);
  Normalisation n{};
  ASSERT_EQ(normalise_with_field(*d, 2500.0f, n), Status::ok);
  EXPECT_EQ(n.scale, 2500.0f);
  EXPECT_EQ(normalise_with_field(*d, 0.0f, n), Status::invalid_settings);
  EXPECT_EQ(normalise_with_field(*d, NAN, n), Status::invalid_settings);
}

TEST(Normalise, RejectsTooFewIdenticalAndPlanarSamples) {
  auto d = std::make_unique<Dataset>();
  Normalisation n{};
  d->count = 8;
  EXPECT_EQ(normalise_sphere_fit(*d, n), Status::too_few_samples);
  d->count = 100;
  for (uint32_t i = 0; i < d->count; ++i) d->samples[i] = RawSample{{100, 200, 300}, {0, 0, 0}};
  EXPECT_EQ(normalise_sphere_fit(*d, n), Status::degenerate_data);
  // A circle in the plane z = 50: a sphere through it is not determined.
  for (uint32_t i = 0; i < d->count; ++i) {
    const double a = 0.0628 * i;
    d->samples[i] = RawSample{{static_cast<int16_t>(std::lround(1000 * std::cos(a))),
                               static_cast<int16_t>(std::lround(1000 * std::sin(a))), 50},
                              {0, 0, 0}};
  }
  EXPECT_EQ(normalise_sphere_fit(*d, n), Status::degenerate_data);
}

TEST(Normalise, IsBitIdenticalForTheSameData) {
  auto a = ahrs::test::paper_data(3);
  auto b = ahrs::test::paper_data(3);
  Normalisation na{}, nb{};
  ASSERT_EQ(normalise_sphere_fit(*a.data, na), Status::ok);
  ASSERT_EQ(normalise_sphere_fit(*b.data, nb), Status::ok);
  EXPECT_EQ(std::memcmp(&na, &nb, sizeof na), 0);
}
