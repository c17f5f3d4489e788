// Why a trial failed, attributed from what the loop flew (results/SCHEMA.md "failure_cause"), the
// same for every method:
//   error -> error, out_of_bounds -> bounds, timeout -> deadlock;
//   collision (with obstacle i, or the ground):
//     tracking   the reference at the collision time was clear of obstacle i's TRUE position by
//                more than the vehicle radius (VehicleCylinderClearance > 0; for the ground: the
//                reference's cylinder above the ground), but the body was not;
//     perception the reference was not clear, and obstacle i was not among the tracked boxes at the
//                last plan before the collision (a static pillar: no cloud point of it then);
//     prediction the reference was not clear of the true motion, but clear of the motion the
//                tracker reported at the last plan (its box centre moved at its velocity, constant
//                from the scan the box was measured at: a reflection at the arena wall, a turn);
//     planner    the reference itself came within the vehicle radius of the obstacle as predicted
//                (the plan was not safe even against what the planner was told).
// The evidence (distances, times) is returned as text for the trial's message.
#pragma once

#include <string>

#include "spot/bench/trial.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/world/world_def.hpp"

namespace spot::loop {

// What the loop knows at a collision.
struct CollisionEvidence {
  // The collision: with the ground (obstacle < 0) or obstacle index `obstacle` of `world`.
  bool ground = false;
  int obstacle = -1;
  double t_s = 0.0;
  // The reference flown at t_s (have_reference false: none was flown yet).
  bool have_reference = false;
  Vec3 reference_p = Vec3::Zero();
  // The true world and the vehicle's collision cylinder; the ground plane.
  const WorldDef* world = nullptr;
  double vehicle_radius_m = 0.3;
  double vehicle_height_m = 0.1;
  double ground_z_m = 0.0;
  // The last plan before the collision: its time, the tracked boxes and the cloud it was given
  // (null: no plan yet), and the time of the scan both were measured at (the cloud's stamp; a plan
  // is given the latest scan, up to a scan period older than the plan).
  double t_plan_s = 0.0;
  double t_scan_s = 0.0;
  const TrackedObstacles* boxes = nullptr;
  const PointCloud* cloud = nullptr;
};

// The attributed cause and its evidence.
struct Attribution {
  bench::FailureCause cause = bench::FailureCause::kPlanner;
  std::string evidence;
};

// The cause of a collision (contract in the file comment).
Attribution AttributeCollision(const CollisionEvidence& e);

}  // namespace spot::loop
