// Exact vertex enumeration of a bounded 3-D H-polytope, and polytope intersection.
//
// MINCO's waypoint map (SPOT paper eq. (5), GCOPTER) writes each interior waypoint as a convex
// combination of the vertices of the intersection of its two pieces' polytopes; this computes them.
#pragma once

#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/types.hpp"

namespace spot {

// Options of EnumerateVertices.
struct VertexOptions {
  // A point is feasible when A_i x - b_i <= tol |A_i| for every face [m].
  double feasibility_tol_m = 1e-9;
  // Two vertices closer than this are the same vertex [m].
  double merge_tol_m = 1e-7;
};

// The vertices of the bounded polytope {A x <= b}, deduplicated, in a deterministic order (sorted
// lexicographically). Empty when the polytope is empty; a flat (lower-dimensional but non-empty)
// polytope yields the vertices of its face. Works by walking the vertex-edge graph from one
// vertex (ratio tests along each edge), so the cost is about (vertices x faces), not faces^3.
// Degenerate vertices (more than three active planes) are handled. Unbounded input returns {}.
std::vector<Vec3> EnumerateVertices(const HPolytope& poly, const VertexOptions& options = {});

// Every vertex by brute force: all triples of planes, 3x3 solve, keep feasible, dedupe (cubic in the
// number of faces). The oracle for EnumerateVertices; also correct on its own.
std::vector<Vec3> EnumerateVerticesBruteForce(const HPolytope& poly,
                                              const VertexOptions& options = {});

// The intersection {x : A1 x <= b1 and A2 x <= b2} (faces stacked, near-duplicate faces removed).
// Its time window is the overlap of the two windows.
HPolytope Intersect(const HPolytope& p1, const HPolytope& p2);

}  // namespace spot
