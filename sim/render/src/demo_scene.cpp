#include "spot/render/demo_scene.hpp"

#include <cmath>

#include "spot/core/rng.hpp"

namespace spot::render {

Scene MakeDemoScene(int obstacles, std::uint64_t seed) {
  Scene s;
  s.arena.lo = Vec3(0, -8, 0);
  s.arena.hi = Vec3(16, 8, 5);
  s.start = Vec3(0, 0, 1.5);
  s.goal = Vec3(16, 0, 1.5);
  s.t_s = 4.0;
  SceneVehicle v;
  v.p = Vec3(5, 0.5, 1.5);
  v.v = Vec3(1, 0, 0);
  s.vehicle = v;
  Rng rng(seed);
  const double sensing_m = 6.0;
  // Rejection sampling: keep clear of start, goal, the vehicle and each other.
  for (int tries = 0; static_cast<int>(s.cylinders.size()) < obstacles && tries < 100000; ++tries) {
    SceneCylinder c;
    c.radius_m = 0.5 * rng.uniform(0.4, 1.0);
    const double y = rng.uniform(-8, 8);  // one draw per statement, y first (as GCC did)
    c.center_xy = Vec2(rng.uniform(0, 16), y);
    bool ok = (c.center_xy - s.start->head<2>()).norm() > c.radius_m + 2.0 &&
              (c.center_xy - s.goal->head<2>()).norm() > c.radius_m + 2.0 &&
              (c.center_xy - v.p.head<2>()).norm() > c.radius_m + 1.0;
    for (const SceneCylinder& o : s.cylinders)
      ok = ok && (c.center_xy - o.center_xy).norm() > c.radius_m + o.radius_m + 0.1;
    if (!ok) continue;
    c.in_sensing_range = (c.center_xy - v.p.head<2>()).norm() - c.radius_m <= sensing_m;
    s.cylinders.push_back(c);
  }
  for (int i = 0; i <= 20; ++i) s.flown_path.push_back(Vec3(0.25 * i, 0.5 * std::sin(0.1 * i), 1.5));
  // Three quintic pieces through waypoints ahead of the vehicle.
  State a;
  a.t_s = 4.0;
  a.p = v.p;
  a.v = v.v;
  State b = a, c = a, d = a;
  b.t_s = 6.0;
  b.p = Vec3(7, 1.2, 1.6);
  c.t_s = 8.0;
  c.p = Vec3(9, 0.4, 1.5);
  d.t_s = 10.0;
  d.p = Vec3(11, 0.0, 1.5);
  d.v = Vec3::Zero();
  const PiecewisePolynomial p0 = PiecewisePolynomial::QuinticBetween(a, b);
  const PiecewisePolynomial p1 = PiecewisePolynomial::QuinticBetween(b, c);
  const PiecewisePolynomial p2 = PiecewisePolynomial::QuinticBetween(c, d);
  s.trajectory = PiecewisePolynomial({4.0, 6.0, 8.0, 10.0}, {p0.coeffs()[0], p1.coeffs()[0], p2.coeffs()[0]});
  Aabb b0, b1;
  b0.lo = Vec3(4.5, -0.5, 0.8);
  b0.hi = Vec3(8.0, 2.0, 2.5);
  b1.lo = Vec3(7.5, -1.0, 0.8);
  b1.hi = Vec3(11.5, 1.5, 2.5);
  s.corridor.push_back(HPolytope::FromAabb(b0));
  HPolytope h1 = HPolytope::FromAabb(b1);
  h1.add_halfspace(Vec3(1, 1, 0).normalized(), Vec3(11.5, 0.5, 0).dot(Vec3(1, 1, 0).normalized()));
  s.corridor.push_back(h1);
  s.path = {{v.p, 4.0}, {b.p, 6.0}, {c.p, 8.0}, {d.p, 10.0}};
  for (std::size_t i = 0; i < s.cylinders.size(); ++i) {
    const SceneCylinder& cyl = s.cylinders[i];
    if (!cyl.in_sensing_range) continue;
    // Points on the side facing the vehicle, every 0.3 m up to 3 m.
    const Vec2 toward = (v.p.head<2>() - cyl.center_xy).normalized();
    for (int k = -3; k <= 3; ++k) {
      const double ang = std::atan2(toward.y(), toward.x()) + 0.25 * k;
      for (double z = 0.3; z <= 3.0; z += 0.3) {
        s.cloud_points.push_back(Vec3(cyl.center_xy.x() + cyl.radius_m * std::cos(ang),
                                      cyl.center_xy.y() + cyl.radius_m * std::sin(ang), z));
        s.cloud_dynamic.push_back(i % 2 ? 1 : 0);
      }
    }
  }
  return s;
}

}  // namespace spot::render
