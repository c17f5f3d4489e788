// Polytope intersection for MINCO's waypoint map (SPOT paper eq. (5), GCOPTER): each interior
// waypoint is a convex combination of the vertices of the intersection of its two pieces'
// polytopes. The vertex enumeration itself is spot::EnumerateVertices (spot/core/polytope_vertices.hpp,
// the project's one implementation, shared with the renderer).
#pragma once

#include "spot/core/hpolytope.hpp"
#include "spot/core/polytope_vertices.hpp"

namespace spot {

// The intersection {x : A1 x <= b1 and A2 x <= b2} (faces stacked, near-duplicate faces removed).
// Its time window is the overlap of the two windows.
HPolytope Intersect(const HPolytope& p1, const HPolytope& p2);

}  // namespace spot
