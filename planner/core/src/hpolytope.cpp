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
  h.A.resize(6, 3);
  h.b.resize(6);
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = 1.0;
    h.A.row(2 * k) = e.transpose();
    h.b(2 * k) = box.hi[k];
    h.A.row(2 * k + 1) = (-e).transpose();
    h.b(2 * k + 1) = -box.lo[k];
  }
  return h;
}

HPolytope HPolytope::normalized() const {
  // Sized once, shrunk only when a degenerate row was dropped: appending face by face
  // (add_halfspace's conservativeResize) reallocated and copied A and b per face.
  HPolytope out;
  out.t_begin_s = t_begin_s;
  out.t_end_s = t_end_s;
  const int m = num_faces();
  out.A.resize(m, 3);
  out.b.resize(m);
  int kept = 0;
  for (int i = 0; i < m; ++i) {
    const double n = A.row(i).norm();
    if (!(n > 1e-12)) continue;
    out.A.row(kept) = A.row(i) / n;
    out.b(kept) = b(i) / n;
    ++kept;
  }
  if (kept < m) {
    out.A.conservativeResize(kept, 3);
    out.b.conservativeResize(kept);
  }
  return out;
}

}  // namespace spot
