// Internal: the Bullet objects behind spot::sim::World (not installed, not included by users).
#pragma once

#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

namespace spot::sim::detail {

// Collision filter groups (Bullet bitmasks).
enum CollisionGroup : int {
  kGroupVehicle = 1 << 6,
  kGroupObstacle = 1 << 7,
  kGroupGround = 1 << 8,
};

// Bullet user index of the vehicle body (obstacles carry their index, the ground kLabelGround).
inline constexpr int kVehicleUserIndex = -100;

// Owns every Bullet object of one world; destruction order is the reverse of declaration.
struct BulletScene {
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btDiscreteDynamicsWorld> world;

  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btCylinderShapeZ>> obstacle_shapes;
  std::vector<std::unique_ptr<btRigidBody>> obstacles;
  std::unique_ptr<btCylinderShapeZ> vehicle_shape;
  std::unique_ptr<btRigidBody> vehicle;

  ~BulletScene();
};

}  // namespace spot::sim::detail
