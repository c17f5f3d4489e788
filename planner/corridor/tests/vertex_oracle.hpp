// Test oracle only (not a library function): every vertex by brute force over all triples of
// planes, 3x3 solve, keep the feasible ones, dedupe. Cubic in the number of faces, independent of
// the edge walk of spot::EnumerateVertices (spot/core/polytope_vertices.hpp) that it checks.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "spot/core/polytope_vertices.hpp"

namespace spot::test {

inline std::vector<Vec3> EnumerateVerticesBruteForce(const HPolytope& poly_in,
                                                     const VertexOptions& options = {}) {
  const HPolytope poly = WithoutDuplicateFaces(poly_in);
  std::vector<Vec3> verts;
  const int m = poly.num_faces();
  for (int i = 0; i < m; ++i) {
    const Vec3 ni = poly.A.row(i).transpose();
    for (int j = i + 1; j < m; ++j) {
      const Vec3 nj = poly.A.row(j).transpose();
      const Vec3 cij = ni.cross(nj);
      for (int k = j + 1; k < m; ++k) {
        const Vec3 nk = poly.A.row(k).transpose();
        const double det = nk.dot(cij);
        if (std::abs(det) < 1e-10) continue;
        const Vec3 x = (poly.b(i) * nj.cross(nk) + poly.b(j) * nk.cross(ni) + poly.b(k) * cij) / det;
        if (!x.allFinite() || ((poly.A * x - poly.b).array() > options.feasibility_tol_m).any()) continue;
        const bool seen = std::any_of(verts.begin(), verts.end(), [&](const Vec3& v) {
          return (v - x).squaredNorm() <= options.merge_tol_m * options.merge_tol_m;
        });
        if (!seen) verts.push_back(x);
      }
    }
  }
  std::sort(verts.begin(), verts.end(), [](const Vec3& a, const Vec3& b) {
    if (a.x() != b.x()) return a.x() < b.x();
    if (a.y() != b.y()) return a.y() < b.y();
    return a.z() < b.z();
  });
  return verts;
}

}  // namespace spot::test
