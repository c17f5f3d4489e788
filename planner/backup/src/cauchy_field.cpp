#include "spot/backup/cauchy_field.hpp"

#include <algorithm>
#include <cmath>

namespace spot {

double ObstacleRadiusFromBox(const TrackedObstacle& obstacle, const CauchyFieldOptions& options) {
  // Cylinders: the horizontal sides carry the diameter; the larger one is robust to a box that is
  // not square (a tracker's box grows along the motion with noise).
  const double side = std::max(obstacle.size.x(), obstacle.size.y());
  return std::max(0.0, 0.5 * (side - options.box_margin_m));
}

Vec3 CauchyForce(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacle& obstacle,
                 const CauchyFieldOptions& options) {
  const double r = ObstacleRadiusFromBox(obstacle, options);
  const double a = 2.0 * r + options.axis_margin_m;  // across the relative velocity
  const double b = a;                                 // along it (docs/algorithms.md "Cauchy": a = b)
  if (!(a > 0.0)) return Vec3::Zero();
  const Vec2 d(p_uav.x() - obstacle.center.x(), p_uav.y() - obstacle.center.y());
  const Vec2 v_rel(obstacle.velocity.x() - v_uav.x(), obstacle.velocity.y() - v_uav.y());
  // Frame aligned with the relative-velocity azimuth; no relative motion: the world frame.
  const double psi = v_rel.squaredNorm() > 1e-18 ? std::atan2(v_rel.y(), v_rel.x()) : 0.0;
  const double c = std::cos(psi);
  const double s = std::sin(psi);
  const double x = c * d.x() + s * d.y();
  const double y = -s * d.x() + c * d.y();
  const double q = 1.0 + x * x / (b * b) + y * y / (a * a);
  const double fx = options.gain * 2.0 * x / (b * b) / (q * q);
  const double fy = options.gain * 2.0 * y / (a * a) / (q * q);
  // Rotate back to the world frame.
  return Vec3(c * fx - s * fy, s * fx + c * fy, 0.0);
}

double ApproachWeight(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacle& obstacle,
                      const CauchyFieldOptions& options) {
  if (!options.approach_weighting) return 1.0;
  const Vec2 d(p_uav.x() - obstacle.center.x(), p_uav.y() - obstacle.center.y());
  const Vec2 v_rel(obstacle.velocity.x() - v_uav.x(), obstacle.velocity.y() - v_uav.y());
  const double vv = v_rel.squaredNorm();
  if (!(vv > options.still_speed_mps * options.still_speed_mps)) return 1.0;
  const double closing = d.dot(v_rel);
  if (!(closing > 0.0)) return 0.0;
  const double t_ca = closing / vv;
  return 1.0 + options.ttc_tau_s / std::max(t_ca, std::max(options.ttc_min_s, 1e-6));
}

Vec3 CauchyForceSum(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacles& obstacles,
                    const CauchyFieldOptions& options) {
  Vec3 sum = Vec3::Zero();
  for (const TrackedObstacle& o : obstacles) {
    const double w = ApproachWeight(p_uav, v_uav, o, options);
    if (w > 0.0) sum += w * CauchyForce(p_uav, v_uav, o, options);
  }
  return sum;
}

Vec3 EscapeDirection(const Vec3& p_uav, const Vec3& v_uav, const TrackedObstacles& obstacles,
                     const Vec3& goal, const CauchyFieldOptions& options) {
  const Vec3 f = CauchyForceSum(p_uav, v_uav, obstacles, options);
  const double n = f.norm();
  if (std::isfinite(n) && n > options.zero_force_tolerance) return f / n;
  const Vec3 g = goal - p_uav;
  const double gn = g.norm();
  if (std::isfinite(gn) && gn > 1e-12) return g / gn;
  return Vec3::UnitX();
}

}  // namespace spot
