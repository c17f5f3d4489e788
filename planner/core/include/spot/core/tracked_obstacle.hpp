// An obstacle as a tracker reports it: an axis-aligned box with a velocity.
#pragma once

#include <vector>

#include "spot/core/types.hpp"

namespace spot {

struct TrackedObstacle {
  // Tracker's identity for the obstacle (ground truth: the obstacle index).
  int id = -1;
  // Box centre, world frame [m].
  Vec3 center = Vec3::Zero();
  // Box side lengths [m].
  Vec3 size = Vec3::Zero();
  // Velocity, world frame [m/s].
  Vec3 velocity = Vec3::Zero();
  // True when p lies inside the box (boundary included).
  bool contains(const Vec3& p) const {
    return ((p - center).cwiseAbs().array() <= 0.5 * size.array()).all();
  }
};

using TrackedObstacles = std::vector<TrackedObstacle>;

}  // namespace spot
