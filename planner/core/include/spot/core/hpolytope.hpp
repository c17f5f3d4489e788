// H-representation polytope {x : A x <= b} in R^3, optionally with the time window it is valid for.
#pragma once

#include <limits>
#include <vector>

#include "spot/core/types.hpp"

namespace spot {

struct HPolytope {
  // One row per face: outward normal (need not be unit).
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  // Offsets, one per face.
  Eigen::VectorXd b;
  // Time window this polytope is valid for [s] (spatio-temporal corridors); [-inf, inf] when static.
  double t_begin_s = -std::numeric_limits<double>::infinity();
  double t_end_s = std::numeric_limits<double>::infinity();

  // Number of faces.
  int num_faces() const { return static_cast<int>(b.size()); }
  // True when A p <= b + tol for every face.
  bool contains(const Vec3& p, double tol = 0.0) const;
  // max_i (A_i p - b_i) / |A_i|: signed distance-like violation (<= 0 inside).
  double max_violation(const Vec3& p) const;
  // Append the half-space n.x <= d.
  void add_halfspace(const Vec3& n, double d);
  // Axis-aligned box as a polytope.
  static HPolytope FromAabb(const Aabb& box);
  // Rows normalised to unit normals (b scaled accordingly); degenerate rows are dropped.
  HPolytope normalized() const;
};

// A corridor: a sequence of polytopes, consecutive ones overlapping.
using Corridor = std::vector<HPolytope>;

}  // namespace spot
