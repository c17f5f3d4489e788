// Random clouds shared by the collision tests (header-only test helper).
#pragma once

#include <vector>

#include "spot/core/rng.hpp"
#include "spot/core/types.hpp"

namespace spot::test {

// n points uniform in the box [lo, hi].
inline std::vector<Vec3> UniformPoints(Rng& rng, std::size_t n, const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> pts(n);
  for (auto& p : pts) {
    for (int a = 0; a < 3; ++a) p[a] = rng.uniform(lo[a], hi[a]);
  }
  return pts;
}

// Clusters of points (blobs of radius ~0.5 m) with one velocity per cluster, like tracked objects.
inline void MovingClusters(Rng& rng, int clusters, int per_cluster, const Vec3& lo, const Vec3& hi,
                           double max_speed, std::vector<Vec3>* pts, std::vector<Vec3>* vel) {
  for (int c = 0; c < clusters; ++c) {
    Vec3 centre, v;
    for (int a = 0; a < 3; ++a) {
      centre[a] = rng.uniform(lo[a], hi[a]);
      v[a] = rng.uniform(-max_speed, max_speed);
    }
    for (int i = 0; i < per_cluster; ++i) {
      pts->push_back(centre + Vec3{rng.normal(0, 0.3), rng.normal(0, 0.3), rng.normal(0, 0.3)});
      vel->push_back(v);
    }
  }
}

// Brute-force distance from q to a point set (+infinity when empty).
inline double BruteDistance(const std::vector<Vec3>& pts, const Vec3& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) best = std::min(best, (p - q).norm());
  return best;
}

}  // namespace spot::test
