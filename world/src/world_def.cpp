#include "spot/world/world_def.hpp"

#include <algorithm>
#include <cmath>

namespace spot {

double ReflectIntoInterval(double x, double lo, double hi, double* sign) {
  const double L = hi - lo;
  if (!(L > 0.0)) {
    if (sign) *sign = 1.0;
    return lo;
  }
  double m = std::fmod(x - lo, 2.0 * L);
  if (m < 0.0) m += 2.0 * L;
  if (m <= L) {
    if (sign) *sign = 1.0;
    return lo + m;
  }
  if (sign) *sign = -1.0;
  return lo + 2.0 * L - m;
}

Vec2 CylinderCenterAt(const CylinderDef& c, const Aabb& arena, double t_s) {
  Vec2 out;
  for (int k = 0; k < 2; ++k)
    out[k] = ReflectIntoInterval(c.center_xy[k] + c.velocity_xy[k] * t_s, arena.lo[k], arena.hi[k],
                                 nullptr);
  return out;
}

Vec2 CylinderVelocityAt(const CylinderDef& c, const Aabb& arena, double t_s) {
  Vec2 out;
  for (int k = 0; k < 2; ++k) {
    double sign = 1.0;
    ReflectIntoInterval(c.center_xy[k] + c.velocity_xy[k] * t_s, arena.lo[k], arena.hi[k], &sign);
    out[k] = sign * c.velocity_xy[k];
  }
  return out;
}

double DistanceToCylinder(const Vec3& p, const CylinderDef& c, const Aabb& arena, double t_s) {
  const Vec2 centre = CylinderCenterAt(c, arena, t_s);
  const double d_r = (p.head<2>() - centre).norm() - c.radius_m;
  const double d_z = std::max(p.z() - c.height_m, -p.z());
  if (d_r <= 0.0 && d_z <= 0.0) return std::max(d_r, d_z);
  const double a = std::max(d_r, 0.0), b = std::max(d_z, 0.0);
  return std::sqrt(a * a + b * b);
}

}  // namespace spot
