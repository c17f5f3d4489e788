#include "spot/core/hpolytope.hpp"

#include <algorithm>

namespace spot {

bool HPolytope::contains(const Vec3& p, double tol) const {
  if (b.size() == 0) return true;
  return ((A * p - b).array() <= tol).all();
}

double HPolytope::max_violation(const Vec3& p) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_faces(); ++i) {
    const double n = A.row(i).norm();
    if (n <= 0.0) continue;
    worst = std::max(worst, (A.row(i).dot(p) - b(i)) / n);
  }
  return worst;
}

void HPolytope::add_halfspace(const Vec3& n, double d) {
  const auto m = A.rows();
  A.conservativeResize(m + 1, 3);
  b.conservativeResize(m + 1);
  A.row(m) = n.transpose();
  b(m) = d;
}

HPolytope HPolytope::FromAabb(const Aabb& box) {
  HPolytope h;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = 1.0;
    h.add_halfspace(e, box.hi[k]);
    h.add_halfspace(-e, -box.lo[k]);
  }
  return h;
}

HPolytope HPolytope::normalized() const {
  HPolytope out;
  out.t_begin_s = t_begin_s;
  out.t_end_s = t_end_s;
  for (int i = 0; i < num_faces(); ++i) {
    const double n = A.row(i).norm();
    if (!(n > 1e-12)) continue;
    out.add_halfspace(A.row(i).transpose() / n, b(i) / n);
  }
  return out;
}

}  // namespace spot
