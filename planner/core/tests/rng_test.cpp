#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/rng.hpp"

namespace spot {
namespace {

TEST(Rng, SameSeedSameStreamAndRecordedHash) {
  Rng a(42), b(42);
  std::uint64_t h = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next_u64();
    ASSERT_EQ(x, b.next_u64());
    h = SplitMix64(h ^ x);
  }
  // Recorded once: the stream must never change across platforms or refactors, or every
  // committed result becomes irreproducible.
  EXPECT_EQ(h, 0x22ca321c4aacbf2cULL) << std::hex << h;
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(1);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12.0, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng r(2);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    sum += z;
    sum2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

TEST(Rng, DerivedSeedsDependOnEveryKeyAndOrder) {
  const auto s = DeriveSeed(1, {HashString("paper"), 10, 3});
  EXPECT_NE(s, DeriveSeed(1, {HashString("paper"), 10, 4}));
  EXPECT_NE(s, DeriveSeed(1, {HashString("paper"), 20, 3}));
  EXPECT_NE(s, DeriveSeed(2, {HashString("paper"), 10, 3}));
  EXPECT_NE(s, DeriveSeed(1, {HashString("smoke"), 10, 3}));
  EXPECT_NE(DeriveSeed(1, {3, 10}), DeriveSeed(1, {10, 3}));
  EXPECT_EQ(s, DeriveSeed(1, {HashString("paper"), 10, 3}));
}

TEST(Rng, UniformIntCoversRangeWithoutBias) {
  Rng r(5);
  int counts[7] = {0};
  for (int i = 0; i < 70000; ++i) counts[r.uniform_int(7)]++;
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

}  // namespace
}  // namespace spot
