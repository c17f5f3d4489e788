// Basic numeric types shared by every module (Eigen only).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spot {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Gravitational acceleration used throughout [m/s^2] (gym-pybullet-drones uses 9.8).
inline constexpr double kGravity_mps2 = 9.8;

// Axis-aligned box [lo, hi] in the world frame [m].
struct Aabb {
  // Lower corner [m].
  Vec3 lo = Vec3::Zero();
  // Upper corner [m].
  Vec3 hi = Vec3::Zero();
  // True when p lies inside (boundary included).
  bool contains(const Vec3& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
};

}  // namespace spot
