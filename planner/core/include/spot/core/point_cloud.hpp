// A point cloud with per-point velocity and a label of what each point hit.
#pragma once

#include <cstdint>
#include <vector>

#include "spot/core/types.hpp"

namespace spot {

// What a sensor ray hit: an obstacle index >= 0, or one of these.
enum PointLabel : std::int32_t {
  kLabelGround = -1,   // the ground plane
  kLabelUnknown = -2,  // a real sensor: no ground-truth label
};

// Structure of arrays; all vectors have the same length. Velocities are zero for static points.
struct PointCloud {
  // Time the cloud was captured [s].
  double stamp_s = 0.0;
  // Point positions, world frame [m].
  std::vector<Vec3> points;
  // Per-point velocity, world frame [m/s]; zero for static points.
  std::vector<Vec3> velocities;
  // Per-point label (obstacle index, kLabelGround or kLabelUnknown).
  std::vector<std::int32_t> labels;

  // Number of points.
  std::size_t size() const { return points.size(); }
  // True when there are no points.
  bool empty() const { return points.empty(); }
  // Remove every point.
  void clear() { points.clear(); velocities.clear(); labels.clear(); }
  // Reserve room for n points.
  void reserve(std::size_t n) { points.reserve(n); velocities.reserve(n); labels.reserve(n); }
  // Append one point.
  void push_back(const Vec3& p, const Vec3& v = Vec3::Zero(), std::int32_t label = kLabelUnknown) {
    points.push_back(p); velocities.push_back(v); labels.push_back(label);
  }
  // True when the point moves (nonzero velocity).
  bool is_dynamic(std::size_t i) const { return velocities[i].squaredNorm() > 0.0; }
};

}  // namespace spot
