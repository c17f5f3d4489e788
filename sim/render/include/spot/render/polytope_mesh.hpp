// Boundary of an H-polytope {x : A x <= b} for drawing: the vertices from spot::EnumerateVertices
// (the project's one vertex enumeration, spot/core/polytope_vertices.hpp), then each face's vertices
// ordered into a convex polygon. No hull library needed.
#pragma once

#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/types.hpp"

namespace spot::render {

// A convex planar polygon on the boundary of a polytope.
struct PolytopeFace {
  // Outward unit normal.
  Vec3 normal = Vec3::UnitZ();
  // Vertices in counter-clockwise order seen from outside (at least 3).
  std::vector<Vec3> vertices;
};

// Vertices and faces of a bounded polytope.
struct PolytopeMesh {
  // Distinct vertices.
  std::vector<Vec3> vertices;
  // Faces with at least three distinct vertices; planes touching only an edge or vertex are skipped.
  std::vector<PolytopeFace> faces;
  // True when nothing was found (empty, degenerate or lower-dimensional polytope).
  bool empty() const { return faces.empty(); }
};

// Options of the enumeration.
struct PolytopeMeshOptions {
  // Feasibility and on-plane tolerance [m] (after normalising the rows).
  double tolerance_m = 1e-7;
  // Two vertices closer than this are merged [m].
  double merge_distance_m = 1e-6;
};

// Enumerate the vertices and faces of `poly` (empty when any coefficient is not finite). Unbounded
// polytopes give an empty mesh: clip them first (append the faces of a bounding box).
PolytopeMesh BuildPolytopeMesh(const HPolytope& poly, const PolytopeMeshOptions& options = {});

// Volume enclosed by a mesh [m^3] (divergence theorem over its faces); 0 when empty.
double MeshVolume(const PolytopeMesh& mesh);

}  // namespace spot::render
