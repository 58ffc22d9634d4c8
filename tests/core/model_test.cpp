#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "ahrs/core/fitness.hpp"
#include "ahrs/core/model.hpp"
#include "ahrs/core/pcg32.hpp"

using namespace ahrs::core;

namespace {
Genes random_genes(Pcg32& rng) {
  Genes g;
  for (float& v : g.s) v = 0.3f * rng.symmetric();
  return g;
}
}  // namespace

TEST(Model, CorrectionUndoesALowerTriangularDistortion) {
  // Distortion D = (I + Kd)·X + b with Kd lower-triangular; its correction A = (I + Kd)^-1 is
  // lower-triangular too, so the model's nine genes can represent it exactly.
  const double kd[3][3] = {{0.2, 0, 0}, {0.05, -0.1, 0}, {-0.03, 0.04, 0.15}};
  const double b[3] = {0.3, -0.2, 0.5};
  // Invert the lower-triangular I + Kd by forward substitution.
  double m[3][3], inv[3][3] = {};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = (i == j) + kd[i][j];
  for (int col = 0; col < 3; ++col)
    for (int i = 0; i < 3; ++i) {
      double acc = (i == col);
      for (int k = 0; k < i; ++k) acc -= m[i][k] * inv[k][col];
      inv[i][col] = acc / m[i][i];
    }
  Genes g{};
  g.s[kK00] = static_cast<float>(1 - inv[0][0]);
  g.s[kK10] = static_cast<float>(-inv[1][0]);
  g.s[kK11] = static_cast<float>(1 - inv[1][1]);
  g.s[kK20] = static_cast<float>(-inv[2][0]);
  g.s[kK21] = static_cast<float>(-inv[2][1]);
  g.s[kK22] = static_cast<float>(1 - inv[2][2]);
  for (int i = 0; i < 3; ++i) {
    double acc = 0;
    for (int j = 0; j < 3; ++j) acc += inv[i][j] * b[j];
    g.s[i] = static_cast<float>(acc);
  }
  Pcg32 rng(1, 2);
  for (int n = 0; n < 100; ++n) {
    double x[3] = {rng.symmetric(), rng.symmetric(), rng.symmetric()};
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (double& v : x) v /= len;
    double d[3];
    for (int i = 0; i < 3; ++i) {
      d[i] = b[i];
      for (int j = 0; j < 3; ++j) d[i] += m[i][j] * x[j];
    }
    const Vec3f c = correct(g, Vec3f{static_cast<float>(d[0]), static_cast<float>(d[1]),
                                     static_cast<float>(d[2])});
    EXPECT_NEAR(c.x, x[0], 2e-6);
    EXPECT_NEAR(c.y, x[1], 2e-6);
    EXPECT_NEAR(c.z, x[2], 2e-6);
  }
}

TEST(Model, TheGaFormulaEqualsThePlainModel) {
  // The GA's fused form and the plain form agree to rounding; the fused one is exact to within
  // one rounding of each fused operation.
  Pcg32 rng(3, 4);
  for (int n = 0; n < 1000; ++n) {
    const Genes g = random_genes(rng);
    const Vec3f d{1.5f * rng.symmetric(), 1.5f * rng.symmetric(), 1.5f * rng.symmetric()};
    const Vec3f plain = correct(g, d);
    const Vec3f fused = corrected(coeffs_of(g), d);
    EXPECT_NEAR(fused.x, plain.x, 1e-6);
    EXPECT_NEAR(fused.y, plain.y, 1e-6);
    EXPECT_NEAR(fused.z, plain.z, 1e-6);
    const double direct =
        std::sqrt(double(plain.x) * plain.x + double(plain.y) * plain.y + double(plain.z) * plain.z);
    EXPECT_NEAR(residual(coeffs_of(g), d), 1.0 - direct, 2e-6) << "sample " << n;
  }
}

TEST(Model, ResidualOfTheIdentityIsOneMinusTheNorm) {
  const Coeffs id = coeffs_of(Genes{});
  EXPECT_FLOAT_EQ(residual(id, Vec3f{0.6f, 0.0f, 0.8f}), 0.0f);
  EXPECT_FLOAT_EQ(residual(id, Vec3f{2.0f, 0.0f, 0.0f}), -1.0f);
  // A sample corrected onto the origin has norm zero: the sum of squares never rounds negative.
  Genes shift{};
  shift.s[kDx0] = 0.3f;
  EXPECT_FLOAT_EQ(residual(coeffs_of(shift), Vec3f{0.3f, 0.0f, 0.0f}), 1.0f);
}

TEST(Model, EvaluatorSumsInSampleOrderAndContinuesFromTheGivenValue) {
  Pcg32 rng(5, 6);
  Genes pop[3] = {random_genes(rng), random_genes(rng), random_genes(rng)};
  Vec3f x[10];
  for (Vec3f& v : x) v = Vec3f{rng.symmetric(), rng.symmetric(), rng.symmetric()};
  Vec3f g[10];
  for (Vec3f& v : g) v = Vec3f{rng.symmetric(), rng.symmetric(), rng.symmetric()};
  g[3] = Vec3f{0, 0, 0};  // a sample without gravity adds nothing to the dip sums
  for (const Vec3f* gravity : {static_cast<const Vec3f*>(nullptr), static_cast<const Vec3f*>(g)}) {
    // Centred dip sums (fitness.hpp): d = c - ref for samples with gravity, exactly 0 without.
    constexpr float kRef = 0.3f;
    Accum whole[3], chunked[3];
    for (Accum* a : {whole, chunked})
      for (int i = 0; i < 3; ++i) a[i] = Accum{0.0f, 0.0f, 0.0f, kRef};
    evaluate_population_scalar(pop, 3, x, gravity, 10, whole);
    evaluate_population_scalar(pop, 3, x, gravity, 4, chunked);
    evaluate_population_scalar(pop, 3, x + 4, gravity ? gravity + 4 : nullptr, 6, chunked);
    for (int i = 0; i < 3; ++i) {
      const float in_one[] = {whole[i].sse, whole[i].s1, whole[i].s2, whole[i].t0};
      const float in_two[] = {chunked[i].sse, chunked[i].s1, chunked[i].s2, chunked[i].t0};
      EXPECT_EQ(std::memcmp(in_one, in_two, sizeof in_one), 0);  // bit-identical
      float sse = 0, s1 = 0, s2 = 0;
      const Coeffs c = coeffs_of(pop[i]);
      for (int k = 0; k < 10; ++k) {
        const Vec3f v = corrected(c, x[k]);
        const float len = std::sqrt(norm2(v));
        const float r = 1.0f - len;
        EXPECT_EQ(r, residual(c, x[k]));
        sse = __builtin_fmaf(r, r, sse);
        if (gravity) {
          const float d = centred_dip(dip_cosine(v, len, g[k]), g[k], kRef);
          if (k == 3) {
            EXPECT_EQ(d, 0.0f);
          } else {
            // kRef·|g|²: these test directions are not unit vectors (a gravity direction is).
            const double gg = double(g[k].x) * g[k].x + double(g[k].y) * g[k].y +
                              double(g[k].z) * g[k].z;
            EXPECT_NEAR(d, dip_cosine(v, len, g[k]) - kRef * gg, 1e-6);
          }
          s1 = s1 + d;
          s2 = __builtin_fmaf(d, d, s2);
        }
      }
      EXPECT_EQ(whole[i].sse, sse);
      EXPECT_EQ(whole[i].s1, s1);
      EXPECT_EQ(whole[i].s2, s2);
      if (!gravity) {
        EXPECT_EQ(whole[i].s1, 0.0f);
        EXPECT_EQ(whole[i].s2, 0.0f);
      }
    }
  }
}
