// Hand-made worlds for the FSM tests: cylinders moving at constant velocity, a synthetic
// ground-truth cloud (surface points within range, each with its cylinder's velocity) and the
// tracker's boxes, and a perfect-tracking kinematic loop that drives a Planner directly.
#pragma once

#include <cmath>
#include <vector>

#include "spot/core/planner.hpp"

namespace spot::test {

// A vertical cylinder centred at c + v (t - 0) on the ground.
struct MovingCylinder {
  Vec2 c = Vec2::Zero();
  double r = 0.3;
  Vec2 v = Vec2::Zero();
  Vec2 at(double t) const { return c + v * t; }
};

// The request a perfect-tracking vehicle flying `active` would send at t_now.
inline PlanRequest MakeRequest(double t_now, const PiecewisePolynomial& active, const Vec3& rest_p,
                               const std::vector<MovingCylinder>& cyl, const Vec3& goal,
                               double latency_s = 0.05, double range_m = 6.0) {
  PlanRequest req;
  req.t_now_s = t_now;
  req.latency_s = latency_s;
  req.goal = goal;
  req.bounds = Aabb{Vec3(-2, -10, 0.8), Vec3(18, 10, 3.0)};
  req.sensing_range_m = range_m;
  req.active = active;
  if (active.empty()) {
    req.measured.p = rest_p;
    req.measured.t_s = t_now;
    req.start = req.measured;
    req.start.t_s = t_now + latency_s;
  } else {
    req.measured = active.state(t_now);
    req.start = active.state(t_now + latency_s);
  }
  req.cloud.stamp_s = t_now;
  const double kPi = 3.14159265358979323846;
  for (std::size_t k = 0; k < cyl.size(); ++k) {
    const Vec2 c = cyl[k].at(t_now);
    const Vec3 v(cyl[k].v.x(), cyl[k].v.y(), 0.0);
    const Vec2 d = c - req.measured.p.head<2>();
    if (d.norm() - cyl[k].r > range_m) continue;
    for (int i = 0; i < 32; ++i) {
      const double a = 2 * kPi * i / 32;
      for (double z = 0.25; z <= 3.5; z += 0.25) {
        const Vec3 p(c.x() + cyl[k].r * std::cos(a), c.y() + cyl[k].r * std::sin(a), z);
        if ((p - req.measured.p).norm() <= range_m) req.cloud.push_back(p, v, int(k));
      }
    }
    TrackedObstacle o;
    o.id = int(k);
    o.center = Vec3(c.x(), c.y(), 2.5);
    o.size = Vec3(2 * cyl[k].r + 0.5, 2 * cyl[k].r + 0.5, 5.0);
    o.velocity = v;
    req.obstacles.push_back(o);
  }
  return req;
}

// Apply a plan result to the active trajectory the way the closed loop does.
inline void Apply(const PlanResult& r, PiecewisePolynomial* active) {
  if (r.status == PlanStatus::kNewTrajectory) *active = r.trajectory;
}

// Number of entries of mode m in a list of switches.
inline int Count(const std::vector<PlannerMode>& switches, PlannerMode m) {
  int n = 0;
  for (PlannerMode s : switches) n += (s == m) ? 1 : 0;
  return n;
}

}  // namespace spot::test
