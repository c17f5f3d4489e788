// Trajectory building blocks shared by SPOT's normal modes and its backup mode (SPOT paper
// Sec. III-C and III-D): a spatio-temporal path -> spatio-temporal corridor -> MINCO minimum-jerk
// trajectory with the durations fixed from the node times, plus the simple fallbacks (a braking
// trajectory to rest, an escape line). Free functions with one options struct each.
#pragma once

#include <string>
#include <vector>

#include "spot/core/dynamic_limits.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/planner.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/corridor/st_corridor.hpp"
#include "spot/minco/traj_opt.hpp"

namespace spot {

// Options of PathToTrajectory (defaults: docs/spot.md, at vmax = 1 m/s).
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
  // Hard caps (no slack; deviation from SPOT's code, whose penalties are soft): every returned
  // trajectory passes spot::WithinLimits (dynamic_limits.hpp, kHandOverTolerance = 1.05) against
  // the optimiser's max_speed_mps / max_accel_mps2. When the optimum overshoots, the optimiser is
  // re-run with the dynamics weight times stiff_weight_factor; if it still overshoots, with every
  // piece duration scaled by k = 1.05 max(v_peak / v_cap, sqrt(a_peak / a_cap)) (at most
  // max_retime_rounds times; the corridor's time windows keep the node times they were built for,
  // the safety monitor re-checks the re-timed trajectory against the predicted obstacles).
  double stiff_weight_factor = 100.0;
  int max_retime_rounds = 3;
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

// The same stop, with T grown (x1.25, at most 12 times) until it is within `limits`
// (kHandOverTolerance); the last attempt is returned if none is.
PiecewisePolynomial BrakingTrajectory(const State& start, const Aabb& bounds,
                                      const DynamicLimits& limits, double decel_mps2,
                                      double min_duration_s = 1.0);

// An escape that gets going (our deviation from SPOT's rest-to-rest straight move, issue 10):
// three pieces along the unit direction `dir` over at most `length_m`:
//   1. a quintic from `start` (p0, v0, a0) to (p1, vc dir, 0) in T1 = max(0.3, 1.875 |vc dir - v0|
//      / (accel_fraction a_max)) s with p1 = p0 + (v0 + vc dir) T1 / 2 + a0 T1^2 / 12 (the
//      minimum-jerk velocity transition: peak acceleration 1.875 dv / T1 from rest);
//   2. constant velocity vc dir;
//   3. a quintic to rest over T3 = 1.875 vc / (accel_fraction a_max) s covering vc T3 / 2.
// vc starts at v_max and is lowered (x0.85) until pieces 1 and 3 fit into length_m; T1 and T3 are
// scaled (x1.2) until the trajectory is within `limits` (kHandOverTolerance). Empty when
// length_m < min_length_m or nothing fits.
struct EscapeLineOptions {
  double accel_fraction = 0.9;   // of limits.max_accel_mps2 [-]
  double min_length_m = 0.2;     // shorter lines are not flown [m]
  double min_cruise_mps = 0.15;  // vc is not lowered below this [m/s]
};
PiecewisePolynomial EscapeLineTrajectory(const State& start, const Vec3& dir, double length_m,
                                         const DynamicLimits& limits,
                                         const EscapeLineOptions& options = {});

// Largest distance from p to the trajectory's samples outside `poly` over [t0, t1] every dt_s
// (max_violation of the polytope; <= 0 when every sample is inside) [m].
double MaxPolytopeViolation(const PiecewisePolynomial& traj, const HPolytope& poly, double t0_s,
                            double t1_s, double dt_s);

}  // namespace spot
