#include "ahrs/core/pcg32.hpp"

#include <gtest/gtest.h>

#include <set>

using ahrs::core::Pcg32;

TEST(Pcg32, MatchesTheReferenceDemoOutput) {
  // pcg32_srandom_r(&rng, 42, 54) in O'Neill's pcg32-demo.
  Pcg32 rng(42u, 54u);
  const uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u,
                               0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (uint32_t e : expected) EXPECT_EQ(rng.next(), e);
}

TEST(Pcg32, SameSeedSameSequenceOtherSeedOther) {
  Pcg32 a(7, 1), b(7, 1), c(8, 1);
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const uint32_t x = a.next();
    EXPECT_EQ(x, b.next());
    differ += x != c.next();
  }
  EXPECT_GT(differ, 95);
}

TEST(Pcg32, BelowStaysInRangeAndHitsEveryValue) {
  Pcg32 rng(3, 4);
  for (uint32_t bound : {1u, 2u, 7u, 9u, 4096u, 4095u}) {
    std::set<uint32_t> seen;
    for (int i = 0; i < 20000; ++i) {
      const uint32_t v = rng.below(bound);
      ASSERT_LT(v, bound);
      seen.insert(v);
    }
    if (bound <= 9) {
      EXPECT_EQ(seen.size(), bound);
    } else if (bound >= 4095) {
      EXPECT_GT(seen.size(), 3900u);
    }
  }
}

TEST(Pcg32, BelowIsUnbiasedForAnAwkwardBound) {
  // bound = 3·2^30: a plain modulo would make 0..2^30-1 twice as likely as the rest.
  Pcg32 rng(11, 12);
  const uint32_t bound = 3u << 30;
  int low = 0;
  const int n = 60000;
  for (int i = 0; i < n; ++i) low += rng.below(bound) < (1u << 30);
  EXPECT_NEAR(static_cast<double>(low) / n, 1.0 / 3.0, 0.01);
}

TEST(Pcg32, UnitAndSymmetricAreExactOnTheirGrids) {
  Pcg32 rng(5, 6);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const float u = rng.unit();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    // A multiple of 2^-24: scaling back gives an integer exactly.
    const float k = u * 16777216.0f;
    ASSERT_EQ(k, static_cast<float>(static_cast<uint32_t>(k)));
    const float s = rng.symmetric();
    ASSERT_GE(s, -1.0f);
    ASSERT_LT(s, 1.0f);
    sum += s;
  }
  EXPECT_NEAR(sum / 100000, 0.0, 0.01);
}

TEST(Pcg32, NextPairIsTwoNexts) {
  // The host's engine draws in pairs; the stream must be the one next() gives, pair after pair
  // and interleaved with single draws, for any seed and stream.
  for (uint64_t seq : {0ull, 1ull, 0x0a4b5c3d2e1f0987ull, ~0ull}) {
    Pcg32 one(seq * 7 + 3, seq), two(seq * 7 + 3, seq);
    for (int i = 0; i < 10000; ++i) {
      uint32_t a = 0, b = 0;
      two.next_pair(a, b);
      ASSERT_EQ(a, one.next()) << i;
      ASSERT_EQ(b, one.next()) << i;
      if (i % 3 == 0) {
        ASSERT_EQ(two.next(), one.next()) << i;
      }
    }
  }
}
