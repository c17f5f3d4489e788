// Polytope intersection: stacked faces, duplicates merged by the core's WithoutDuplicateFaces.
#include "spot/corridor/vertices.hpp"

#include <algorithm>

namespace spot {

HPolytope Intersect(const HPolytope& p1, const HPolytope& p2) {
  HPolytope both;
  both.A.resize(p1.num_faces() + p2.num_faces(), 3);
  both.b.resize(p1.num_faces() + p2.num_faces());
  both.A << p1.A, p2.A;
  both.b << p1.b, p2.b;
  both.t_begin_s = std::max(p1.t_begin_s, p2.t_begin_s);
  both.t_end_s = std::min(p1.t_end_s, p2.t_end_s);
  return WithoutDuplicateFaces(both);
}

}  // namespace spot
