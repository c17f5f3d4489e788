// Trajectory building blocks shared by SPOT's normal modes and its backup mode (SPOT paper
// Sec. III-C and III-D): a spatio-temporal path -> spatio-temporal corridor -> MINCO minimum-jerk
// trajectory with the durations fixed from the node times, plus the simple fallbacks (a braking
// trajectory to rest, a straight rest-to-rest move). Free functions with one options struct each.
#pragma once

#include <string>
#include <vector>

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/corridor/st_corridor.hpp"
#include "spot/minco/traj_opt.hpp"

namespace spot {

// Options of PathToTrajectory (defaults: reference.md Sec. 4 at vmax = 1 m/s).
struct PathTrajectoryOptions {
  // Corridor: seeds until 6 m of path, dynamic points every 0.2 s, windows of at most 2 s,
  // CIRI with robot radius 0.5 m, 4 iterations, box margin 1 m.
  StCorridorOptions corridor;
  // MINCO s = 3 optimisation: weights 1e4 / 1e5, smoothing 0.6, 16 quadrature points, L-BFGS 16.
  TrajOptOptions optimizer;
  // Path nodes closer in time than this to their predecessor are dropped [s].
  double min_piece_duration_s = 0.1;
  // An optimised trajectory leaving its corridor by more than this is rejected [m].
  double max_corridor_violation_m = 0.1;
  // When segment k >= 1 of the corridor fails, keep the path up to node k and build that instead.
  bool truncate_at_failed_segment = true;
  // On optimiser failure, fall back to the unoptimised MINCO through the corridor nodes.
  bool fallback_unoptimized = true;
  // A trajectory (optimised or fallback) is refused when its sampled speed or acceleration exceeds
  // this factor times the optimiser's limits (the penalties are soft) [-].
  double fallback_limit_factor = 1.5;
};

// How PathToTrajectory ended.
enum class PathTrajectoryStatus {
  kOptimized,        // corridor built, optimiser succeeded
  kFallback,         // corridor built, optimiser failed; MINCO through the nodes (finite) returned
  kEmptyPath,        // fewer than two usable nodes
  kCorridorFailed,   // the corridor could not be built
  kOptimizerFailed,  // optimiser failed (NaN, infeasible) and no fallback was usable
};
// Name of a status.
const char* to_string(PathTrajectoryStatus s);

// Result of PathToTrajectory.
struct PathTrajectoryResult {
  PathTrajectoryStatus status = PathTrajectoryStatus::kEmptyPath;
  // The trajectory from start.t_s, ending at rest at the last corridor node (empty on failure).
  PiecewisePolynomial trajectory;
  // The corridor (with node pairs and time windows).
  StCorridor corridor;
  // The path actually used (first node = start).
  std::vector<PathNode> path;
  // Optimiser cost evaluations (work counter).
  int evaluations = 0;
  // Why it failed or which fallback ran.
  std::string message;
  // True when a trajectory is returned.
  bool ok() const {
    return status == PathTrajectoryStatus::kOptimized || status == PathTrajectoryStatus::kFallback;
  }
};

// The path with its first node replaced by (start.p, start.t_s) and every node closer in time than
// min_dt_s to its predecessor (or not later than start) dropped.
std::vector<PathNode> AnchorPath(const State& start, const std::vector<PathNode>& path,
                                 double min_dt_s);

// Corridor of `path` (anchored at start) among `cloud`, then MINCO minimum-jerk from `start` (p, v, a)
// to rest at the last corridor node, piece durations = corridor node time differences.
PathTrajectoryResult PathToTrajectory(const State& start, const std::vector<PathNode>& path,
                                      const PointCloud& cloud,
                                      const PathTrajectoryOptions& options = {});

// A stop: quintic from `start` to rest at start.p + v T / 2 (clamped into `bounds`), T = max(min_T,
// 2 |v| / decel) [decel m/s^2, min_duration_s s].
PiecewisePolynomial BrakingTrajectory(const State& start, const Aabb& bounds,
                                      double decel_mps2 = 1.0, double min_duration_s = 1.0);

// Minimum-jerk quintic from `start` to rest at `goal` with duration 1.875 d / speed (rest-to-rest
// peak speed = speed), at least min_duration_s.
PiecewisePolynomial StraightTrajectory(const State& start, const Vec3& goal, double speed_mps,
                                       double min_duration_s = 0.5);

// Largest distance from p to the trajectory's samples outside `poly` over [t0, t1] every dt_s
// (max_violation of the polytope; <= 0 when every sample is inside) [m].
double MaxPolytopeViolation(const PiecewisePolynomial& traj, const HPolytope& poly, double t0_s,
                            double t1_s, double dt_s);

}  // namespace spot
