// Nearest-distance queries against the static part of a point cloud (SPOT paper, Sec. III-B,
// "Collision checking": a kd-tree over the stationary points).
//
// One interface, three interchangeable implementations:
//   kNanoflann  - nanoflann kd-tree in double precision (the hot path);
//   kPcl        - PCL's KdTreeFLANN (float precision, ~1e-6 relative error), kept for comparison;
//   kBruteForce - a linear scan, the oracle for tests and benchmarks.
// Library headers stay out of this file (PCL and nanoflann live in one .cpp each).
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "spot/core/types.hpp"

namespace spot {

// Which implementation a StaticIndex uses.
enum class StaticIndexBackend { kNanoflann, kPcl, kBruteForce };
// Name of a backend ("nanoflann", "pcl", "brute_force").
const char* to_string(StaticIndexBackend b);

// Result of one nearest-point query.
struct NearestPoint {
  // Euclidean distance to the nearest point [m]; +infinity when the index is empty.
  double distance_m = std::numeric_limits<double>::infinity();
  // The nearest point itself [m] (undefined when found == false).
  Vec3 point = Vec3::Zero();
  // False when the index holds no points.
  bool found = false;
};

// Immutable nearest-neighbour index over a fixed set of 3-D points. Thread-safe for queries.
class StaticIndex {
 public:
  virtual ~StaticIndex() = default;
  // Nearest stored point to q.
  virtual NearestPoint nearest(const Vec3& q) const = 0;
  // Distance to the nearest stored point [m] (+infinity when empty).
  virtual double distance(const Vec3& q) const { return nearest(q).distance_m; }
  // min(distance to the nearest point, cap_m) [m]; implementations may prune the search at cap_m.
  virtual double distance_within(const Vec3& q, double cap_m) const {
    const double d = distance(q);
    return d < cap_m ? d : cap_m;
  }
  // Number of stored points.
  virtual std::size_t size() const = 0;
  // The implementation behind this index.
  virtual StaticIndexBackend backend() const = 0;
};

// Build an index of the given backend over `points` (copied). Never returns null.
std::unique_ptr<StaticIndex> MakeStaticIndex(StaticIndexBackend backend, std::vector<Vec3> points);

}  // namespace spot
