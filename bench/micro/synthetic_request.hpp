// A planning request seen by an analytic 360 x 20 lidar (6 m, +-30 deg, 0.4 m above the body) in a
// generated world: the shared input of the planner-cycle benchmarks (SPOT, SUPER, SOGM).
#pragma once

#include <cmath>

#include "spot/core/planner.hpp"
#include "spot/world/world_def.hpp"

namespace spot {
namespace bench {

inline constexpr double kPi = 3.14159265358979323846;

// Ground-truth segmented lidar scan of `world` at time t from the vehicle at p.
inline PlanRequest SyntheticRequest(const WorldDef& world, const Vec3& p, double t,
                             const PiecewisePolynomial& active) {
  PlanRequest req;
  req.t_now_s = t;
  req.latency_s = 0.05;
  req.goal = world.goal;
  req.bounds = Aabb{Vec3(world.arena.lo.x() - 2, world.arena.lo.y() - 2, 0.8),
                    Vec3(world.arena.hi.x() + 2, world.arena.hi.y() + 2, 3.0)};
  req.active = active;
  if (active.empty()) {
    req.measured.p = p;
    req.measured.t_s = t;
    req.start = req.measured;
    req.start.t_s = t + req.latency_s;
  } else {
    req.measured = active.state(t);
    req.start = active.state(t + req.latency_s);
  }
  const Vec3 o = req.measured.p + Vec3(0, 0, 0.4);
  req.cloud.stamp_s = t;
  const double range = 6.0;
  for (int h = 0; h < 360; ++h) {
    const double az = 2 * kPi * h / 360;
    for (int v = 0; v < 20; ++v) {
      const double el = (-30.0 + 60.0 * v / 19) * kPi / 180;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = range;
      int hit = -3;
      if (d.z() < 0) {
        const double s = -o.z() / d.z();
        if (s < best) { best = s; hit = kLabelGround; }
      }
      for (std::size_t k = 0; k < world.cylinders.size(); ++k) {
        const CylinderDef& c = world.cylinders[k];
        const Vec2 cc = CylinderCenterAt(c, world.arena, t);
        const Vec2 q = o.head<2>() - cc;
        const Vec2 dh = d.head<2>();
        const double a = dh.squaredNorm(), b = 2 * q.dot(dh), cq = q.squaredNorm() - c.radius_m * c.radius_m;
        const double disc = b * b - 4 * a * cq;
        if (a < 1e-12 || disc < 0) continue;
        const double s = (-b - std::sqrt(disc)) / (2 * a);
        if (s > 0 && s < best && o.z() + s * d.z() <= c.height_m) { best = s; hit = int(k); }
      }
      if (hit == -3) continue;
      Vec3 vel = Vec3::Zero();
      if (hit >= 0) {
        const Vec2 vv = CylinderVelocityAt(world.cylinders[hit], world.arena, t);
        vel = Vec3(vv.x(), vv.y(), 0);
      }
      req.cloud.push_back(o + best * d, vel, hit);
    }
  }
  for (std::size_t k = 0; k < world.cylinders.size(); ++k) {
    const CylinderDef& c = world.cylinders[k];
    const Vec2 cc = CylinderCenterAt(c, world.arena, t);
    if ((cc - req.measured.p.head<2>()).norm() - c.radius_m > range) continue;
    const Vec2 vv = CylinderVelocityAt(c, world.arena, t);
    TrackedObstacle ob;
    ob.id = int(k);
    ob.center = Vec3(cc.x(), cc.y(), 0.5 * c.height_m);
    ob.size = Vec3(2 * c.radius_m + 0.5, 2 * c.radius_m + 0.5, c.height_m);
    ob.velocity = Vec3(vv.x(), vv.y(), 0);
    req.obstacles.push_back(ob);
  }
  return req;
}

}  // namespace bench
}  // namespace spot
