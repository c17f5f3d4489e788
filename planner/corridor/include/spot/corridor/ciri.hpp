// CIRI-style convex decomposition around a seed segment (SUPER, Ren et al., Sci. Robot. 2025; FIRI,
// Wang et al. 2024), as used by SPOT (paper Sec. III-C) and by the SUPER baseline. Reference §5.
//
// For the seed segment a-b, obstacle points and a bounding box: start from an ellipsoid around a-b
// (long semi-axis |ab|/2 + robot radius, the other two shrunk until no point is inside). Then, for
// `iterations` rounds: in the ellipsoid's metric take the nearest remaining point; add the plane
// tangent to its robot-radius sphere with the ellipsoid-tangent normal; when that plane would cut
// the segment, use instead the plane tangent to the sphere at its point closest to the segment;
// drop every point whose whole sphere lies beyond the new plane; repeat until no point remains;
// then replace the ellipsoid by the polytope's MVIE and start over.
//
// Guarantee (tested): the polytope contains a and b, and every obstacle point p is at least the
// robot radius outside it along some face: max_i (A_i p - b_i) / |A_i| >= robot_radius_m, hence
// dist(p, polytope) >= robot_radius_m.
#pragma once

#include <string>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/types.hpp"
#include "spot/corridor/ellipsoid.hpp"

namespace spot {

// Outcome of a convex decomposition.
enum class CorridorStatus {
  kSuccess,
  kSeedInCollision,   // an obstacle point lies within the robot radius of the seed segment
  kInvalidInput,      // NaN/inf in the seed or points, or a seed outside the box
  kEmptyPolytope,     // the resulting polytope has no interior
  kNumericalFailure,  // the MVIE failed
  kEmptyPath,         // a corridor was asked for a path with fewer than two nodes
};
// Name of a status.
const char* to_string(CorridorStatus s);

// Options of BuildPolytope / BuildCorridor. Defaults are SPOT's (docs/spot.md); SUPER uses
// iterations = 2 and its own robot radius.
struct CorridorOptions {
  // Obstacle points are inflated by this radius [m].
  double robot_radius_m = 0.5;
  // CIRI rounds (plane generation + MVIE) [count].
  int iterations = 4;
  // The bounding box is the seed segment's box grown by this margin on every side [m].
  double box_margin_m = 1.0;
  // When true the box is further clipped to `bounds` (grown where needed to keep a and b inside).
  bool clip_to_bounds = false;
  // Planning volume used when clip_to_bounds is set [m].
  Aabb bounds;
  // The first round's ellipsoid: false (default) ours (|ab| / 2 + r along the seed, the others
  // shrunk until no point is inside); true SPOT's and SUPER's code's (SupersSeedEllipsoid).
  bool supers_seed = false;
  // MVIE solver options (a relative volume gap of 1e-6 is plenty to steer the planes; FIRI's run of
  // SPOT's and SUPER's code with mvie.solver = MvieSolver::kFiri).
  MvieOptions mvie = MvieOptions{1e-6, 8.0, 50, 40};
};

// CIRI as SPOT's and SUPER's code run it: their seed ellipsoid and FIRI's MVIE with their settings.
// The option `codes_ciri`: the default of spot and spot-nobackup; measured for super-1 and super-5
// and off there (docs/deviations.md "CIRI as SPOT's code builds it").
CorridorOptions WithCodesCiri(CorridorOptions options);

// The seed ellipsoid of SPOT's and SUPER's code (CIRI::findEllipsoid): for a seed longer than
// 0.1 m, semi-axes f = |ab| / 2 along it and f^2 / (f + robot_r) across, centred on it; the nearest
// point inside sets the first cross axis after a roll about the seed that brings the point into its
// plane, then the nearest point still inside sets the second (each loop at most 100 times; raw
// points, not inflated); a shorter seed gets the unit ball at its midpoint.
Ellipsoid SupersSeedEllipsoid(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, double robot_r);
// The box SupersSeedEllipsoid's first pass keeps its points in: the bounding box of the ellipsoid
// {center + rotation diag(axes) u : |u| <= 1} (half-extent |row k of rotation diag(axes)| along
// axis k) grown by a relative 1e-9 and 1e-12 m, so that it holds every point whose computed metric
// distance |diag(axes)^-1 rotation^T (p - center)| is at most 1 (test Ciri.SupersSeedBoxHoldsEveryPointTheFullTestKeeps).
Aabb SupersSeedBox(const Vec3& center, const Mat3& rotation, const Vec3& axes);

// Result of one decomposition.
struct PolytopeResult {
  CorridorStatus status = CorridorStatus::kInvalidInput;
  // The polytope (unit-normal rows; box faces included). Time window left at [-inf, inf].
  HPolytope polytope;
  // The ellipsoid whose metric generated the final round's planes (the seed ellipsoid or an MVIE).
  Ellipsoid ellipsoid;
  // Why it failed, empty on success.
  std::string message;
};

// The bounding box of segment a-b grown by options.box_margin_m, clipped to options.bounds when
// options.clip_to_bounds is set (but always containing a and b).
Aabb SeedBox(const Vec3& a, const Vec3& b, const CorridorOptions& options);

// One CIRI polytope around the seed segment a-b (a == b allowed) among `points`, inside `box`.
PolytopeResult BuildPolytope(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points,
                             const Aabb& box, const CorridorOptions& options);

// Result of BuildCorridor.
struct CorridorResult {
  CorridorStatus status = CorridorStatus::kEmptyPath;
  // One polytope per path segment (empty on failure).
  Corridor polytopes;
  // Index of the failing segment, -1 on success.
  int failed_segment = -1;
  // Why it failed, empty on success.
  std::string message;
};

// A static corridor: one BuildPolytope per segment of `path` (box from SeedBox), all against the
// same point set. Stops at the first failing segment.
CorridorResult BuildCorridor(const std::vector<Vec3>& path, const std::vector<Vec3>& points,
                             const CorridorOptions& options);

}  // namespace spot
