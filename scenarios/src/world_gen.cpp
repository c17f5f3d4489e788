#include "spot/scenario/world_gen.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "spot/core/rng.hpp"

namespace spot::scenario {

std::uint64_t TrialSeed(std::uint64_t campaign_seed, const std::string& scenario_name,
                        int obstacles, int trial) {
  return DeriveSeed(campaign_seed, {HashString(scenario_name), static_cast<std::uint64_t>(obstacles),
                                    static_cast<std::uint64_t>(trial)});
}

namespace {

// Horizontal distance from a point to a cylinder's surface (negative inside).
double SurfaceDistanceXY(const Vec2& centre, double radius, const Vec3& p) {
  return (p.head<2>() - centre).norm() - radius;
}

}  // namespace

bool TryGenerateWorld(const ScenarioSpec& spec, int obstacles, std::uint64_t seed, WorldDef* out,
                      std::string* error) {
  const ObstacleSpec& o = spec.obstacles;
  WorldDef world;
  world.arena = spec.arena;
  world.start = spec.start;
  world.goal = spec.goal;
  world.cylinders.reserve(static_cast<std::size_t>(std::max(obstacles, 0)));
  // One stream for placement, another for velocities: changing the velocity model then leaves
  // the placement (and so the static layout of a "static forest" twin) unchanged.
  Rng rng(seed);
  Rng velocity_rng = rng.split(0x76656c6f63697479ULL);
  const double x_lo = spec.arena.lo.x(), x_hi = spec.arena.hi.x();
  const double y_lo = spec.arena.lo.y(), y_hi = spec.arena.hi.y();
  for (int i = 0; i < obstacles; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < o.max_spawn_attempts && !placed; ++attempt) {
      CylinderDef c;
      const double diameter = o.diameter_m.lo + (o.diameter_m.hi - o.diameter_m.lo) * rng.uniform();
      c.radius_m = 0.5 * diameter;
      c.height_m = o.height_m;
      // One draw per statement: argument order is unspecified (GCC draws right to left, Clang left
      // to right). y first keeps the worlds every committed result was made with.
      const double uy = rng.uniform();
      const double ux = rng.uniform();
      c.center_xy = Vec2(x_lo + (x_hi - x_lo) * ux, y_lo + (y_hi - y_lo) * uy);
      if (SurfaceDistanceXY(c.center_xy, c.radius_m, spec.start) < o.clear_of_start_goal_m) continue;
      if (SurfaceDistanceXY(c.center_xy, c.radius_m, spec.goal) < o.clear_of_start_goal_m) continue;
      bool overlaps = false;
      for (const CylinderDef& other : world.cylinders) {
        if ((other.center_xy - c.center_xy).norm() < other.radius_m + c.radius_m + o.min_gap_m) {
          overlaps = true;
          break;
        }
      }
      if (overlaps) continue;
      world.cylinders.push_back(c);
      placed = true;
    }
    if (!placed) {
      if (error) {
        std::ostringstream m;
        m << "cannot place cylinder " << i + 1 << " of " << obstacles << " after "
          << o.max_spawn_attempts << " attempts (arena too small or too crowded for "
          << "clear_of_start_goal_m/min_gap_m)";
        *error = m.str();
      }
      return false;
    }
  }
  for (CylinderDef& c : world.cylinders) {
    switch (o.velocity_model) {
      case VelocityModel::kSpeedHeading: {
        const double speed = velocity_rng.uniform(o.speed_mps.lo, o.speed_mps.hi);
        const double heading = velocity_rng.uniform(0.0, 2.0 * M_PI);
        c.velocity_xy = Vec2(speed * std::cos(heading), speed * std::sin(heading));
        break;
      }
      case VelocityModel::kPerAxis:
      {
        const double vy = velocity_rng.uniform(o.axis_velocity_mps.lo, o.axis_velocity_mps.hi);
        const double vx = velocity_rng.uniform(o.axis_velocity_mps.lo, o.axis_velocity_mps.hi);
        c.velocity_xy = Vec2(vx, vy);  // y drawn first, as above
        break;
      }
      case VelocityModel::kStatic:
        c.velocity_xy = Vec2::Zero();
        break;
    }
  }
  *out = std::move(world);
  return true;
}

WorldDef GenerateWorld(const ScenarioSpec& spec, int obstacles, std::uint64_t seed) {
  WorldDef w;
  std::string error;
  if (!TryGenerateWorld(spec, obstacles, seed, &w, &error)) throw std::runtime_error(error);
  return w;
}

}  // namespace spot::scenario
