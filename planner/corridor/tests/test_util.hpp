// Shared helpers of the corridor tests: random polytopes and clouds from a seeded spot::Rng.
#pragma once

#include <cmath>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/rng.hpp"

namespace spot::test {

// A uniformly random unit vector.
inline Vec3 RandomUnit(Rng& rng) {
  for (;;) {
    Vec3 v{rng.normal(), rng.normal(), rng.normal()};
    if (v.norm() > 1e-6) return v.normalized();
  }
}

// Box [-1, 1]^3 cut by `planes` random half-spaces at distance [0.3, 1.2] from the origin.
inline HPolytope RandomPolytope(Rng& rng, int planes) {
  HPolytope p = HPolytope::FromAabb(Aabb{Vec3(-1, -1, -1), Vec3(1, 1, 1)});
  for (int i = 0; i < planes; ++i) {
    const Vec3 n = RandomUnit(rng);
    p.add_halfspace(n, rng.uniform(0.3, 1.2));
  }
  return p;
}

// Points on the surfaces of `count` random spheres (radius 0.2-0.8 m) inside `box`.
inline std::vector<Vec3> RandomSphereCloud(Rng& rng, const Aabb& box, int count, int points_each) {
  std::vector<Vec3> pts;
  for (int s = 0; s < count; ++s) {
    Vec3 c;
    for (int k = 0; k < 3; ++k) c[k] = rng.uniform(box.lo[k], box.hi[k]);
    const double r = rng.uniform(0.2, 0.8);
    for (int i = 0; i < points_each; ++i) pts.push_back(c + r * RandomUnit(rng));
  }
  return pts;
}

}  // namespace spot::test
