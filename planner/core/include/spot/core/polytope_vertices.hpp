// Exact vertex enumeration of a bounded 3-D H-polytope: the project's one implementation, used by
// the corridor code (MINCO's waypoint map, SPOT paper eq. (5)) and the renderer's meshes.
#pragma once

#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/types.hpp"

namespace spot {

// Options of EnumerateVertices.
struct VertexOptions {
  // A point is feasible when A_i x - b_i <= tol |A_i| for every face [m].
  double feasibility_tol_m = 1e-9;
  // Two vertices closer than this are the same vertex; a plane within it of a vertex is active [m].
  double merge_tol_m = 1e-7;
};

// The polytope with unit-normal rows and near-duplicate rows merged (the tighter offset kept);
// rows of (near-)zero norm are dropped. The time window is kept.
HPolytope WithoutDuplicateFaces(const HPolytope& poly);

// The largest ball inside {A x <= b}: its centre and radius (negative when the polytope is empty:
// then the point of least maximal violation). `bounded` is false when the radius is unbounded
// (the polytope is unbounded in every direction of some cone). Solved exactly by an active-set
// simplex in (x, r) with Bland's rule (a few pivots for tens of faces; no barrier, no tolerance gap).
struct ChebyshevBall {
  Vec3 center = Vec3::Zero();
  double radius_m = 0.0;
  bool bounded = false;
};
ChebyshevBall LargestInscribedBall(const HPolytope& poly);

// The vertices of the bounded polytope {A x <= b}, deduplicated, in a deterministic order (sorted
// lexicographically). Empty when the polytope is empty; a flat (lower-dimensional but non-empty)
// polytope yields the vertices of its face. Works by walking the vertex-edge graph from one vertex
// reached from the largest inscribed ball's centre (ratio tests along each edge), so the cost is
// about (vertices x faces), not faces^3. Degenerate vertices (more than three active planes) are
// handled. Unbounded input returns {}.
std::vector<Vec3> EnumerateVertices(const HPolytope& poly, const VertexOptions& options = {});

}  // namespace spot
