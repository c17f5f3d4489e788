// Plain definition of a generated world (arena and moving cylinders), shared by the scenario
// generator, the simulator, the renderer and the tests. Obstacle motion is closed form: constant
// velocity with elastic reflection of the centre at the arena boundary, per axis.
#pragma once

#include <vector>

#include "spot/core/types.hpp"

namespace spot {

// A vertical cylinder standing on the ground.
struct CylinderDef {
  // Centre (x, y) at t = 0 [m].
  Vec2 center_xy = Vec2::Zero();
  // Radius [m].
  double radius_m = 0.35;
  // Height [m] (from z = 0).
  double height_m = 5.0;
  // Velocity (x, y) at t = 0 [m/s].
  Vec2 velocity_xy = Vec2::Zero();
};

struct WorldDef {
  // Region the obstacle centres move in (x, y); z range is the ceiling of the world [m].
  Aabb arena;
  // Obstacles.
  std::vector<CylinderDef> cylinders;
  // Vehicle start position [m] (at rest, yaw 0).
  Vec3 start = Vec3::Zero();
  // Goal position [m].
  Vec3 goal = Vec3::Zero();
};

// Reflect x into [lo, hi] as an elastic bounce would (triangle wave); returns the position and
// sets *sign to +1 or -1, the factor the velocity has been multiplied by.
double ReflectIntoInterval(double x, double lo, double hi, double* sign);

// Centre (x, y) of cylinder c at time t [s] under reflection at the arena's x-y box.
Vec2 CylinderCenterAt(const CylinderDef& c, const Aabb& arena, double t_s);
// Velocity (x, y) of cylinder c at time t [s].
Vec2 CylinderVelocityAt(const CylinderDef& c, const Aabb& arena, double t_s);

// Exact distance from point p to the surface of cylinder c at time t (negative inside) [m].
double DistanceToCylinder(const Vec3& p, const CylinderDef& c, const Aabb& arena, double t_s);

}  // namespace spot
