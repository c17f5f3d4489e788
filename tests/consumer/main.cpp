// A program outside SPOT bench flying SPOT through the installed public headers (the test
// spot_install_consumer). No simulator: a vehicle that tracks perfectly follows whatever the
// planner returns, sensing one static pillar on the straight line and one cylinder crossing it.
// Exit 0 when the flight reaches the goal without coming within the vehicle's radius of either
// obstacle (checked every 10 ms against their true motion), 1 otherwise. Usage: spot_consumer [SEED].
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "spot/core/planner.hpp"
#include "spot/spot/spot_planner.hpp"

namespace {

// A vertical cylinder (ground to above the arena) at c + v t.
struct Cylinder {
  spot::Vec2 c;
  double r;
  spot::Vec2 v;
  spot::Vec2 at(double t) const { return c + v * t; }
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kVehicleRadius_m = 0.3;  // the paper vehicle's collision cylinder
constexpr double kGoalTolerance_m = 1.0;  // success: within 1 m of the goal

// What the vehicle flying `active` would send at t: its state, the cylinders' surface points
// within sensing range (velocity of their cylinder), a tracked box for the moving one.
spot::PlanRequest Request(double t, const spot::PiecewisePolynomial& active, const spot::Vec3& start,
                          const spot::Vec3& goal, const std::vector<Cylinder>& cylinders) {
  spot::PlanRequest req;
  req.t_now_s = t;
  req.latency_s = 0.05;
  req.goal = goal;
  req.bounds = spot::Aabb{spot::Vec3(-2, -6, 0.8), spot::Vec3(12, 6, 3.0)};
  if (active.empty()) {
    req.measured.p = start;
    req.measured.t_s = t;
    req.start = req.measured;
    req.start.t_s = t + req.latency_s;
  } else {
    req.measured = active.state(t);
    req.start = active.state(t + req.latency_s);
  }
  req.cloud.stamp_s = t;
  for (std::size_t k = 0; k < cylinders.size(); ++k) {
    const Cylinder& cyl = cylinders[k];
    const spot::Vec2 c = cyl.at(t);
    const spot::Vec3 v(cyl.v.x(), cyl.v.y(), 0.0);
    for (int i = 0; i < 32; ++i) {
      const double a = 2 * kPi * i / 32;
      for (double z = 0.25; z <= 3.5; z += 0.25) {
        const spot::Vec3 p(c.x() + cyl.r * std::cos(a), c.y() + cyl.r * std::sin(a), z);
        if ((p - req.measured.p).norm() <= req.sensing_range_m) req.cloud.push_back(p, v, int(k));
      }
    }
    if (cyl.v.squaredNorm() > 0.0) {
      spot::TrackedObstacle box;
      box.id = int(k);
      box.center = spot::Vec3(c.x(), c.y(), 2.0);
      box.size = spot::Vec3(2 * cyl.r + 0.5, 2 * cyl.r + 0.5, 4.0);
      box.velocity = v;
      req.obstacles.push_back(box);
    }
  }
  return req;
}

// Smallest distance between the vehicle's surface and a cylinder's over [t0, t1] [m].
double Clearance(const spot::PiecewisePolynomial& active, const spot::Vec3& rest, double t0, double t1,
                 const std::vector<Cylinder>& cylinders) {
  double least = INFINITY;
  for (double t = t0; t <= t1; t += 0.01) {
    const spot::Vec3 p = active.empty() ? rest : active.position(t);
    for (const Cylinder& cyl : cylinders)
      least = std::fmin(least, (p.head<2>() - cyl.at(t)).norm() - cyl.r - kVehicleRadius_m);
  }
  return least;
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  const spot::Vec3 start(0, 0, 1.5);
  const spot::Vec3 goal(10, 0, 1.5);
  // A static pillar just off the straight line, and a cylinder crossing it at 0.4 m/s that
  // reaches the line (x = 7) after about 8 s, when the vehicle gets there.
  const std::vector<Cylinder> cylinders = {{spot::Vec2(4.0, 0.2), 0.5, spot::Vec2(0, 0)},
                                           {spot::Vec2(7.0, 3.2), 0.4, spot::Vec2(0, -0.4)}};

  spot::SpotPlanner planner;  // the paper's parameters (vmax = 1 m/s)
  planner.reset(seed);
  spot::PiecewisePolynomial active;
  double least = INFINITY;
  int trajectories = 0;
  double t = 0.0;
  for (; t < 60.0 && planner.mode() != spot::PlannerMode::kGoalReached; t += planner.period_s()) {
    const spot::PlanRequest req = Request(t, active, start, goal, cylinders);
    const spot::PlanResult r = planner.plan(req);
    if (r.status == spot::PlanStatus::kError) {
      std::printf("planner error at t = %.1f s: %s\n", t, r.message.c_str());
      return 1;
    }
    if (r.status == spot::PlanStatus::kNewTrajectory) {
      if (!r.trajectory.all_finite() || (r.trajectory.position(req.start.t_s) - req.start.p).norm() > 1e-6) {
        std::printf("trajectory at t = %.1f s does not start at the requested state\n", t);
        return 1;
      }
      active = r.trajectory;
      ++trajectories;
    }
    least = std::fmin(least, Clearance(active, start, t, t + planner.period_s(), cylinders));
  }
  const spot::Vec3 end = active.empty() ? start : active.position(t);
  const double to_goal = (end - goal).norm();
  std::printf("spot_consumer: %d trajectories, %.1f s, %.2f m from the goal, least clearance %.2f m\n",
              trajectories, t, to_goal, least);
  if (least <= 0.0) {
    std::printf("FAIL: the vehicle touched an obstacle\n");
    return 1;
  }
  if (planner.mode() != spot::PlannerMode::kGoalReached || to_goal > kGoalTolerance_m) {
    std::printf("FAIL: the goal was not reached\n");
    return 1;
  }
  return 0;
}
