// Headings fanned out around a direction, nearest first: the k-th of n is `dir` turned about the
// vertical by 0, +1, -1, +2, -2, ... steps of 2 pi / n (the backup's escape lines and escape
// heading, ST-RRT*'s goal-region points).
#pragma once

#include <Eigen/Geometry>

#include "spot/core/types.hpp"

namespace spot {

// The k-th alternating turn of n [rad]: 0, +2 pi / n, -2 pi / n, +4 pi / n, ...
inline double AlternatingAngle(int k, int n) {
  constexpr double kPi = 3.14159265358979323846;
  const int j = (k + 1) / 2;
  return (k % 2 == 1 ? 1.0 : -1.0) * j * 2.0 * kPi / n;
}

// `dir` turned about +z by AlternatingAngle(k, n) (k = 0: dir itself).
inline Vec3 AlternatingHeading(const Vec3& dir, int k, int n) {
  return Eigen::AngleAxisd(AlternatingAngle(k, n), Vec3::UnitZ()) * dir;
}

}  // namespace spot
