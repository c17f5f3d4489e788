// The spatio-temporal safe flight corridor of a spatio-temporal path (SPOT paper Sec. III-C,
// docs/spot.md "Spatio-temporal corridor").
//
// Seeds are the path nodes until `max_length_m` of path. For each segment [n_i, n_j] the obstacle
// set is O_ij = O^s (static points) u O^d_ij, the dynamic points propagated with their velocities
// (constant-velocity model, from the cloud's stamp) at t_i, t_i + dt, ..., t_j. Segments longer in
// time than `max_window_s` are split so no window exceeds it (the paper constrains t_j - t_i <= 2 s).
// Each polytope is a CIRI polytope (ciri.hpp) and carries its time window [t_i, t_j]. Where two
// neighbours overlap by less than `min_overlap_m` (Chebyshev radius of their intersection), a
// small joining polytope around the junction node is inserted (with its own node pair).
#pragma once

#include <string>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/corridor/ciri.hpp"

namespace spot {

// Options of BuildSpatioTemporalCorridor. Defaults are SPOT's.
struct StCorridorOptions {
  // Per-polytope decomposition (robot radius 0.5 m, 4 iterations, box margin 1 m).
  CorridorOptions ciri;
  // Only the first this much of the path is covered [m].
  double max_length_m = 6.0;
  // Prediction step of dynamic points inside a window [s].
  double prediction_dt_s = 0.2;
  // Longest time window of one polytope [s]; longer segments are split.
  double max_window_s = 2.0;
  // Near the root (our addition for SPOT's backup; 0 = off, SPOT's normal modes): segment parts
  // starting within near_root_span_s of the first node use windows of at most near_root_window_s,
  // so each polytope only sees the dynamic points where they are at the matching times (an
  // approaching obstacle's whole 2 s sweep would otherwise fill the escape's first polytope).
  double near_root_window_s = 0.0;
  double near_root_span_s = 0.0;
  // Neighbours whose intersection has a Chebyshev radius below this get a joining polytope [m].
  double min_overlap_m = 0.1;
  // Half-length of the joining polytope's seed segment on each side of the junction [m]
  // (capped at a quarter of the adjacent segments).
  double join_half_length_m = 0.3;
};

// A corridor over nodes: polytope k covers the path from nodes[k] to nodes[k+1] during
// [nodes[k].t_s, nodes[k+1].t_s]; its stored time window (the one its obstacles were sampled over)
// contains that interval. nodes.size() == polytopes.size() + 1.
struct StCorridor {
  // The polytopes, with time windows.
  Corridor polytopes;
  // The nodes bounding each polytope's piece (seeds, split points and joining points).
  std::vector<PathNode> nodes;
  // Source path segment of each polytope (-1 for a joining polytope).
  std::vector<int> source_segment;
};

// Result of BuildSpatioTemporalCorridor.
struct StCorridorResult {
  CorridorStatus status = CorridorStatus::kEmptyPath;
  // The corridor (empty on failure).
  StCorridor corridor;
  // Index (into the input path) of the failing segment, -1 on success.
  int failed_segment = -1;
  // Why it failed, empty on success.
  std::string message;
};

// Obstacle points of the window [t0, t1]: every static point once, every dynamic point at
// t0, t0 + dt, ..., t1 (t1 included) propagated from cloud.stamp_s with its velocity.
std::vector<Vec3> WindowObstaclePoints(const PointCloud& cloud, double t0_s, double t1_s,
                                       double dt_s);
// The same list without the points (static) and tracks (dynamic) that are finite and lie, along
// some axis, wholly at or beyond box grown by margin_m: the points BuildPolytope(.., box, ..) with
// robot radius margin_m keeps are the same, in the same order, and so is its result.
std::vector<Vec3> WindowObstaclePoints(const PointCloud& cloud, double t0_s, double t1_s,
                                       double dt_s, const Aabb& box, double margin_m);

// The spatio-temporal corridor of `path` (times strictly increasing) among `cloud` (velocities set
// for dynamic points, zero for static ones). Fails at the first segment that fails.
StCorridorResult BuildSpatioTemporalCorridor(const std::vector<PathNode>& path,
                                             const PointCloud& cloud,
                                             const StCorridorOptions& options = {});

}  // namespace spot
