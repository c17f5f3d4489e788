// The Bullet world: obstacle motion, contacts, exact clearance and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/rng.hpp"
#include "spot/sim/controller.hpp"
#include "spot/sim/world.hpp"

namespace spot::sim {
namespace {

WorldDef RandomWorld(std::uint64_t seed, int n) {
  Rng rng(seed);
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  for (int i = 0; i < n; ++i) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(0, 16), rng.uniform(-8, 8)};
    c.radius_m = rng.uniform(0.2, 0.5);
    c.height_m = 5.0;
    const double speed = rng.uniform(0.0, 0.5), heading = rng.uniform(0, 2 * M_PI);
    c.velocity_xy = speed * Vec2(std::cos(heading), std::sin(heading));
    w.cylinders.push_back(c);
  }
  return w;
}

WorldModel ModelOf(const WorldDef& w) {
  WorldModel m;
  m.world = w;
  return m;
}

TEST(Obstacles, TenMinutesInBulletStayInTheArenaAndKeepTheirSpeed) {
  const WorldDef w = RandomWorld(21, 30);
  RigidBodyState s;
  s.p = Vec3(-50, -50, 3);  // far away, motors off: it falls, no matter
  WorldModel m = ModelOf(w);
  m.ground_contact_z_m = -1e9;
  World world(m, s);
  const int steps = 10 * 60 * 240;
  std::vector<Vec2> prev(w.cylinders.size());
  for (int i = 0; i < world.num_obstacles(); ++i) prev[static_cast<std::size_t>(i)] = world.obstacle_center_bullet(i);
  long straight_steps = 0;
  double max_speed_error = 0.0;
  RigidBodyState hold = s;
  for (int k = 0; k < steps; ++k) {
    if (k % 240 == 0) {  // keep the vehicle from falling forever (it is not under test)
      hold.t_s = world.time_s();
      world.set_vehicle(hold);
    }
    world.step({0, 0, 0, 0});
    for (int i = 0; i < world.num_obstacles(); ++i) {
      const std::size_t iu = static_cast<std::size_t>(i);
      const Vec2 c = world.obstacle_center_bullet(i);
      ASSERT_GE(c.x(), w.arena.lo.x());
      ASSERT_LE(c.x(), w.arena.hi.x());
      ASSERT_GE(c.y(), w.arena.lo.y());
      ASSERT_LE(c.y(), w.arena.hi.y());
      const double speed = w.cylinders[iu].velocity_xy.norm();
      const double moved = (c - prev[iu]).norm() / world.dt_s();
      ASSERT_LE(moved, speed + 1e-9);
      // Away from a bounce the displacement per step is exactly the speed; across a bounce the
      // velocity has flipped sign on one axis, which the closed form reports.
      const Vec2 v_now = world.obstacle_velocity(i);
      ASSERT_NEAR(v_now.norm(), speed, 1e-12);
      const Vec2 expected = prev[iu] + v_now * world.dt_s();
      if ((expected - c).norm() < 1e-9) {
        ++straight_steps;
        max_speed_error = std::max(max_speed_error, std::abs(moved - speed));
      }
      prev[iu] = c;
    }
  }
  EXPECT_GT(straight_steps, static_cast<long>(0.95 * steps * 30));
  EXPECT_LT(max_speed_error, 1e-6);
}

TEST(Contacts, VehicleTouchingACylinderIsReportedWithItsIndexAndKind) {
  WorldDef w;
  w.arena = Aabb{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  CylinderDef a;
  a.center_xy = Vec2(5, 0);
  a.radius_m = 0.5;
  CylinderDef b = a;
  b.center_xy = Vec2(10, 0);
  b.velocity_xy = Vec2(0.0, 0.0);
  CylinderDef moving = a;
  moving.center_xy = Vec2(5, 5);
  moving.velocity_xy = Vec2(0.2, 0.0);
  w.cylinders = {a, b, moving};
  World world(ModelOf(w), RigidBodyState{});
  RigidBodyState s;
  s.p = Vec3(5 - 0.8 - 0.01, 0, 1.5);  // 1 cm gap to obstacle 0 (r 0.5 + 0.3)
  world.set_vehicle(s);
  EXPECT_TRUE(world.contacts().empty());
  s.p.x() = 5 - 0.8 + 0.01;  // 1 cm penetration
  world.set_vehicle(s);
  ASSERT_EQ(world.contacts().size(), 1u);
  EXPECT_EQ(world.contacts()[0].obstacle, 0);
  EXPECT_EQ(world.contacts()[0].kind, ContactKind::kStatic);
  EXPECT_NEAR(world.contacts()[0].depth_m, 0.01, 2e-3);
  s.p = Vec3(5, 5 - 0.79, 1.5);
  world.set_vehicle(s);
  ASSERT_EQ(world.contacts().size(), 1u);
  EXPECT_EQ(world.contacts()[0].obstacle, 2);
  EXPECT_EQ(world.contacts()[0].kind, ContactKind::kDynamic);
  s.p = Vec3(2, 0, 0.04);  // disc 5 cm thick half-height: touches the ground plane
  world.set_vehicle(s);
  ASSERT_FALSE(world.contacts().empty());
  EXPECT_EQ(world.contacts()[0].kind, ContactKind::kGround);
}

TEST(Clearance, ClosedFormMatchesBruteForceOverBothCylinders) {
  Rng rng(4);
  const Aabb arena{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  for (int trial = 0; trial < 200; ++trial) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(4, 6), rng.uniform(-1, 1)};
    c.radius_m = rng.uniform(0.2, 0.5);
    c.height_m = rng.uniform(1.0, 3.0);
    const Vec3 p{rng.uniform(3, 7), rng.uniform(-2, 2), rng.uniform(0.5, 4.0)};
    const double r = 0.3, h = 0.1;
    const double closed = VehicleCylinderClearance(p, r, h, c, arena, 0.0);
    if (closed <= 0.0) continue;  // the brute force below measures separation only
    // Brute force: the minimum of DistanceToCylinder over a dense sampling of the vehicle solid's
    // boundary (discs and side).
    double brute = 1e9;
    for (int i = 0; i < 720; ++i) {
      const double th = 2 * M_PI * i / 720;
      for (int k = 0; k <= 10; ++k) {
        const double z = p.z() - 0.5 * h + h * k / 10.0;
        for (double rr : {r, 0.5 * r, 0.0}) {
          const Vec3 q(p.x() + rr * std::cos(th), p.y() + rr * std::sin(th), z);
          brute = std::min(brute, DistanceToCylinder(q, c, arena, 0.0));
        }
      }
    }
    EXPECT_NEAR(closed, brute, 2e-3) << "trial " << trial;
    EXPECT_LE(closed, brute + 1e-9);
  }
}

// The body at its attitude: the tilted vehicle cylinder's clearance from a vertical obstacle against
// a brute force over its surface (both discs and the side, 1 mm and 0.5 deg), separated or touching
// (the signed distance of the horizontal part); upright it is the closed form of the centre.
TEST(Clearance, TiltedBodyMatchesBruteForceAndUprightTheClosedForm) {
  Rng rng(5);
  const Aabb arena{Vec3(0, -8, 0), Vec3(16, 8, 6)};
  const double r = 0.3, h = 0.1;
  int near = 0;
  for (int trial = 0; trial < 150; ++trial) {
    CylinderDef c;
    c.center_xy = Vec2{rng.uniform(4, 6), rng.uniform(-1, 1)};
    c.radius_m = rng.uniform(0.2, 0.5);
    c.height_m = 5.0;
    const double heading = rng.uniform(0, 2 * M_PI), gap = rng.uniform(-0.02, 0.3);
    RigidBodyState s;
    s.q = Quat(Eigen::AngleAxisd(rng.uniform(0, 0.6), Vec3(rng.normal(), rng.normal(), 0.0).normalized()));
    // Centre at `gap` + r from the surface along `heading` (so the body is near the obstacle).
    s.p = Vec3(c.center_xy.x() + (c.radius_m + r + gap) * std::cos(heading),
               c.center_xy.y() + (c.radius_m + r + gap) * std::sin(heading), rng.uniform(1.0, 3.0));
    const double got = VehicleCylinderClearance(s, r, h, c, arena, 0.0);
    // Brute force: min over surface points of the horizontal distance to the axis minus R (the
    // obstacle spans the body's heights), signed through the centre of the body disc.
    const Eigen::Matrix3d R = s.q.toRotationMatrix();
    double brute = 1e9;
    bool inside = false;
    for (int i = 0; i < 720; ++i) {
      const double th = 2 * M_PI * i / 720;
      for (int k = 0; k <= 20; ++k) {
        for (int rr = 0; rr <= 300; rr += (k == 0 || k == 20) ? 1 : 300) {
          const Vec3 local(1e-3 * rr * std::cos(th), 1e-3 * rr * std::sin(th), -0.5 * h + h * k / 20.0);
          const Vec3 q = s.p + R * local;
          const double dq = (q.head<2>() - c.center_xy).norm() - c.radius_m;
          brute = std::min(brute, dq);
          inside |= dq < 0.0;
        }
      }
    }
    if (!inside) {
      EXPECT_NEAR(got, brute, 1e-3) << "trial " << trial;
      EXPECT_LE(got, brute + 1e-9) << "trial " << trial;
    } else {
      EXPECT_LT(got, 0.0) << "trial " << trial;
      EXPECT_GE(got, brute - 1e-3) << "trial " << trial;  // at most as deep as the deepest point
    }
    near += std::abs(got) < 0.02 ? 1 : 0;
    // Upright, the closed form of the centre.
    RigidBodyState up = s;
    up.q = Quat::Identity();
    EXPECT_NEAR(VehicleCylinderClearance(up, r, h, c, arena, 0.0), VehicleCylinderClearance(s.p, r, h, c, arena, 0.0), 1e-12);
    // Not needed below -1 m: the bound along the centre line is returned, a lower bound.
    const double bound = VehicleCylinderClearance(s, r, h, c, arena, 0.0, -1.0);
    EXPECT_LE(bound, got + 1e-12);
    EXPECT_GE(bound, got - 0.01);
  }
  EXPECT_GE(near, 10);
}

TEST(Clearance, TiltedVehicleLowestPointIsClosedForm) {
  RigidBodyState s;
  s.p = Vec3(0, 0, 1.0);
  const double tilt = 0.3;
  s.q = Quat(Eigen::AngleAxisd(tilt, Vec3::UnitX()));
  const double got = VehicleGroundClearance(s, 0.3, 0.1, 0.0);
  EXPECT_NEAR(got, 1.0 - 0.05 * std::cos(tilt) - 0.3 * std::sin(tilt), 1e-12);
}

std::uint64_t HashState(std::uint64_t h, const RigidBodyState& s) {
  const double vals[] = {s.t_s, s.p.x(), s.p.y(), s.p.z(), s.v.x(), s.v.y(), s.v.z(), s.q.w(), s.q.x(),
                         s.q.y(), s.q.z(), s.w_body.x(), s.w_body.y(), s.w_body.z()};
  for (double v : vals) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  }
  return h;
}

std::uint64_t FlyAndHash() {
  World world(ModelOf(RandomWorld(8, 30)), RigidBodyState{0.0, Vec3(0, 0, 1.5)});
  DslPidController ctrl(world.model().vehicle);
  State a, b;
  a.p = Vec3(0, 0, 1.5);
  b.p = Vec3(8, 3, 2.5);
  b.t_s = 10.0;
  const PiecewisePolynomial traj = PiecewisePolynomial::QuinticBetween(a, b);
  std::uint64_t h = 1469598103934665603ull;
  Rpm4 rpm{};
  for (int i = 0; i < 2400; ++i) {
    if (i % 5 == 0) {
      const double t = world.time_s();
      rpm = ctrl.compute(world.vehicle(), {traj.position(t), traj.velocity(t), traj.acceleration(t), 0.3}, 5 * world.dt_s());
    }
    world.step(rpm);
    h = HashState(h, world.vehicle());
    h = (h ^ world.contacts().size()) * 1099511628211ull;
  }
  return h;
}

TEST(Determinism, TwoRunsGiveIdenticalStateTraces) {
  const std::uint64_t h1 = FlyAndHash();
  const std::uint64_t h2 = FlyAndHash();
  EXPECT_EQ(h1, h2);
}

}  // namespace
}  // namespace spot::sim
