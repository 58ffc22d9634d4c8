// The accelerometer term: on a vehicle that cannot tumble the field magnitude alone leaves the
// calibration undetermined (a small residual, a heading tens of degrees wrong); the constancy of
// the dip between gravity and the corrected field pins it down.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "ahrs/core/ga.hpp"
#include "tilted_data.hpp"

using namespace ahrs::core;

namespace {
struct Fit {
  GaResult result;
  Normalisation norm;
};
Fit fit(const Dataset& d, float dip_weight, uint64_t seed) {
  Fit out{};
  EXPECT_EQ(normalise_sphere_fit(d, out.norm), Status::ok);
  GaSettings s = preset_paper();
  s.seed = seed;
  s.dip_weight = dip_weight;
  auto ga = std::make_unique<GaRun>();
  EXPECT_EQ(ga->start(d, out.norm, s), Status::ok);
  while (!ga->step(2000)) {
  }
  EXPECT_EQ(ga->finish(out.result), Status::ok);
  return out;
}
}  // namespace

TEST(AccelTerm, FixesTheHeadingOfAVehicleThatCannotTumble) {
  const ahrs::test::TiltedBoard board;
  const auto d = board.manoeuvre(30, 1);
  const Fit magnitude = fit(*d, 0.0f, 1);
  const Fit dip = fit(*d, 4.0f, 1);
  const double e_mag = board.heading_rms(magnitude.result.genes, magnitude.norm, 30);
  const double e_dip = board.heading_rms(dip.result.genes, dip.norm, 30);
  std::printf("+-30 deg envelope: heading RMS %.2f deg magnitude-only (field rms %.4f), "
              "%.2f deg with the accelerometer term (field rms %.4f)\n",
              e_mag, magnitude.result.fitness.rms, e_dip, dip.result.fitness.rms);
  // The magnitude fit's residual is as small as the dip fit's (a good fitness), its heading not.
  EXPECT_LT(magnitude.result.fitness.rms, 1.05f * dip.result.fitness.rms);
  EXPECT_GT(e_mag, 3.0) << "magnitude-only heading error";
  EXPECT_LT(e_dip, 1.0) << "heading error with the accelerometer term";
  // The dip spread it minimised is smaller too.
  EXPECT_LT(dip.result.fitness.dip_spread, magnitude.result.fitness.dip_spread);
  EXPECT_GT(dip.result.fitness.dip_count, 4000u);
}

TEST(AccelTerm, ReportsDipStatisticsWithoutUsingThem) {
  const ahrs::test::TiltedBoard board;
  const auto d = board.manoeuvre(90, 2);
  const Fit f = fit(*d, 0.0f, 2);
  // Full sphere: the magnitude suffices; the dip is sin(70°) = 0.94 with a small spread.
  EXPECT_LT(board.heading_rms(f.result.genes, f.norm, 90), 1.0);
  EXPECT_NEAR(std::abs(f.result.fitness.dip_mean), 0.94, 0.02);
  EXPECT_LT(f.result.fitness.dip_spread, 0.03f);
  EXPECT_EQ(f.result.fitness.total, f.result.fitness.sse);  // weight 0: total is the magnitude sum
}

TEST(AccelTerm, SamplesWithoutGravityAreLeftOut) {
  const ahrs::test::TiltedBoard board;
  auto d = board.manoeuvre(30, 3);
  // Mark a quarter as taken while turning fast (zeros) and a few as accelerating (1.5 g).
  for (uint32_t i = 0; i < d->count; i += 4) d->samples[i].acc[0] = d->samples[i].acc[1] =
      d->samples[i].acc[2] = 0;
  for (uint32_t i = 1; i < 200; i += 4)
    for (int16_t& a : d->samples[i].acc) a = static_cast<int16_t>(a * 3 / 2);
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d, n), Status::ok);
  const FitnessSummary s = dataset_fitness(Genes{}, *d, n, 4.0f, 0.1f);
  EXPECT_EQ(s.dip_count, d->count - d->count / 4 - 50);
  EXPECT_EQ(gravity_direction(*d, 0, 0.1f).x, 0.0f);
  const Vec3f g = gravity_direction(*d, 2, 0.1f);
  EXPECT_NEAR(std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z), 1.0, 1e-6);
}

TEST(AccelTerm, WithoutAnAccelerometerTheTermIsOff) {
  auto d = ahrs::test::paper_data(4, 2000);  // acc_scale 0: no accelerometer
  Normalisation n{};
  ASSERT_EQ(normalise_sphere_fit(*d.data, n), Status::ok);
  GaSettings with = preset_paper(), without = preset_paper();
  with.generations = without.generations = 500;
  with.dip_weight = 4.0f;
  GaResult a{}, b{};
  for (auto [s, r] : {std::pair{&with, &a}, std::pair{&without, &b}}) {
    auto ga = std::make_unique<GaRun>();
    ASSERT_EQ(ga->start(*d.data, n, *s), Status::ok);
    while (!ga->step(1000)) {
    }
    ASSERT_EQ(ga->finish(*r), Status::ok);
  }
  EXPECT_EQ(std::memcmp(&a.genes, &b.genes, sizeof a.genes), 0);
  EXPECT_EQ(a.fitness.dip_count, 0u);
}
