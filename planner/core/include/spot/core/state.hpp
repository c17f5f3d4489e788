// Kinematic state of the vehicle at one instant (world frame, absolute time).
#pragma once

#include "spot/core/types.hpp"

namespace spot {

// Position and its derivatives at absolute time t_s; yaw in radians.
struct State {
  // Absolute time [s] (simulation clock).
  double t_s = 0.0;
  // Position [m].
  Vec3 p = Vec3::Zero();
  // Velocity [m/s].
  Vec3 v = Vec3::Zero();
  // Acceleration [m/s^2].
  Vec3 a = Vec3::Zero();
  // Jerk [m/s^3].
  Vec3 j = Vec3::Zero();
  // Heading [rad].
  double yaw_rad = 0.0;
};

}  // namespace spot
