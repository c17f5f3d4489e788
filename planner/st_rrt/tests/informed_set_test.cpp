// The informed sampler (planner/st_rrt/src/informed_set.hpp) against its definition: every sample
// lies in the spheroid and in the bounds (containment), and the samples are uniform on that
// intersection: the share of them in each of 8 octant boxes around the centre matches the share
// of an independent Monte Carlo estimate of the intersection's volume (uniform points of the whole
// bounds, kept when inside the spheroid), within 5 standard errors. Spheroids as the paper's arena
// makes them (far larger than its 6 m of height), rotated ones, and one whose box misses the bounds.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "../src/informed_set.hpp"

namespace spot {
namespace {

using st_rrt_detail::InformedSample;
using st_rrt_detail::InSpheroid;
using st_rrt_detail::SpheroidFrame;

int Octant(const Vec3& p, const Vec3& c) {
  return (p.x() > c.x() ? 1 : 0) + (p.y() > c.y() ? 2 : 0) + (p.z() > c.z() ? 4 : 0);
}

TEST(InformedSet, SamplesAreUniformOnTheSpheroidWithinTheBounds) {
  const Aabb bounds{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  struct Case {
    Vec3 a, b;
    double major;
  };
  const Case cases[] = {
      {Vec3(0, 0, 1.5), Vec3(16, 0, 1.5), 2.0 * 16.0},   // the paper's start and goal, c_best = 2 d
      {Vec3(3, -2, 1.0), Vec3(12, 5, 4.0), 13.0},        // rotated, a tighter set
      {Vec3(8, 0, 3), Vec3(9, 1, 3), 1.6},               // a small spheroid well inside
  };
  Rng rng(5), oracle_rng(6);
  for (const Case& c : cases) {
    const SpheroidFrame f(c.a, c.b);
    const double r1 = 0.5 * c.major, r2 = 0.5 * std::sqrt(c.major * c.major - f.d * f.d);
    const Vec3 centre = f.centre + Vec3(0.37, -0.21, 0.13);  // octants not aligned with symmetries
    std::array<double, 8> got{}, want{};
    int drawn = 0, failed = 0;
    for (int k = 0; k < 20000; ++k) {
      Vec3 s;
      if (!InformedSample(rng, f, r1, r2, bounds, 9, &s)) {
        ++failed;
        continue;
      }
      ASSERT_TRUE(bounds.contains(s));
      ASSERT_TRUE(InSpheroid(f, r1, r2, s));
      got[Octant(s, centre)] += 1.0;
      ++drawn;
    }
    EXPECT_LT(failed, 20000 / 20);  // 9 misses in a row are rare
    int kept = 0;
    while (kept < 40000) {
      const Vec3 s = st_rrt_detail::InBox(oracle_rng, bounds.lo, bounds.hi);
      if (!InSpheroid(f, r1, r2, s)) continue;
      want[Octant(s, centre)] += 1.0;
      ++kept;
    }
    for (int o = 0; o < 8; ++o) {
      const double p = want[o] / kept, q = got[o] / drawn;
      const double se = std::sqrt(p * (1 - p) / drawn + p * (1 - p) / kept) + 1e-12;
      EXPECT_LT(std::abs(p - q), 5.0 * se) << "octant " << o << " major " << c.major;
    }
  }
  // A spheroid whose box misses the bounds, a flat one and a NaN one: no sample.
  Vec3 s;
  EXPECT_FALSE(InformedSample(rng, SpheroidFrame(Vec3(40, 0, 1), Vec3(44, 0, 1)), 3.0, 2.0, bounds, 9, &s));
  EXPECT_FALSE(InformedSample(rng, SpheroidFrame(Vec3(1, 0, 1), Vec3(5, 0, 1)), 2.0, 0.0, bounds, 9, &s));
  EXPECT_FALSE(InformedSample(rng, SpheroidFrame(Vec3(1, 0, 1), Vec3(5, 0, 1)), std::nan(""), 1.0, bounds, 9, &s));
}

}  // namespace
}  // namespace spot
