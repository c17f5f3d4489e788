// The wu2024ICRA baseline, our best identification (docs/baselines.md "wu2024ICRA"): Wu, Chen, Shi,
// Alonso-Mora, "Decentralized multi-agent trajectory planning in dynamic environments with
// spatiotemporal occupancy grid maps", ICRA 2024. Method `sogm`, top speed 1 m/s.
//
// Every 0.5 s:
//   1. predict a spatio-temporal occupancy grid (st_occupancy.hpp) from the ground-truth tracked
//      boxes and velocities (its authors used motion capture) and the static cloud points;
//   2. kinodynamic space-time A* (st_astar.hpp) from the start state, horizon 5 s;
//   3. a time-indexed corridor: one CIRI polytope (planner/corridor) per path segment of at most
//      `segment_steps` lattice steps, among the predicted body voxels of the layers the segment
//      spans (so each polytope is valid over its own time window), split further when the seed
//      meets an obstacle;
//   4. a minimum-snap MINCO trajectory (planner/minco) inside the corridor, durations fixed by the
//      lattice times, ending with the lattice's velocity at the corridor's end, followed by a stop
//      to rest (BrakeToRest from that end state): every handed-over trajectory ends at rest.
//      A result (stop included) above 1.05x the caps is optimised again with stiffer penalties,
//      then with stretched durations verified against the occupancy grid at every sample's own time.
// After `max_failures` consecutive failed replans it stops (emergency hover: a brake-to-rest
// trajectory) and keeps trying from the hover. No backup: in a deadlock it hovers.
#pragma once

#include <cstdint>
#include <string>

#include "spot/core/planner.hpp"
#include "spot/sogm/st_astar.hpp"
#include "spot/sogm/st_occupancy.hpp"

namespace spot::sogm {

// Options of the SOGM planner (defaults: docs/baselines.md "wu2024ICRA" where it gives numbers).
struct SogmOptions {
  // Method name reported by name().
  std::string name = "sogm";
  // Top speed [m/s] and acceleration limit of the trajectory [m/s^2].
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 2.5;
  // These are the method's caps (the comparison's hard limits): no trajectory above
  // kHandOverTolerance (1.05) x them is handed over (sogm_planner.cpp: stiffer penalties, then
  // durations stretched and checked against the occupancy prediction, else the replan fails).
  // Replanning period [s].
  double period_s = 0.5;
  // Consecutive failed replans before the emergency hover.
  int max_failures = 3;
  // Vehicle radius [m].
  double robot_radius_m = 0.3;
  // Occupancy prediction (voxel 0.1 m, 0.2 s layers, 5 s horizon).
  StOccupancyOptions occupancy;
  // Space-time search (same voxel and step; velocity in the state; weighted heuristic as in
  // kinodynamic A* front ends, e.g. Fast-Planner's lambda_heu).
  StAStarOptions search = [] {
    StAStarOptions o;
    o.heuristic_weight = 2.0;
    o.max_expansions = 40000;
    return o;
  }();
  // Longest corridor segment [lattice steps] (5 steps = 1 s).
  int segment_steps = 5;
  // Corridor polytopes cover at most this much of the path [s] (the rest of the horizon is only
  // searched, as the trajectory is replanned long before).
  double corridor_horizon_s = 3.0;
  // CIRI rounds and bounding box margin [m].
  int ciri_iterations = 2;
  double corridor_bound_m = 1.0;
  // Trajectory optimisation budget [cost evaluations].
  int traj_max_evaluations = 200;
  // An optimised trajectory leaving its corridor by more than this is rejected [m]
  // (spot::CheckFlyable, dynamic_limits.hpp).
  double max_corridor_violation_m = 0.05;
  // Within this distance of the goal (and slow) the planner reports kGoalReached [m].
  double goal_reached_m = 0.3;
};

// The SOGM planner (one instance per trial).
class SogmPlanner : public Planner {
 public:
  explicit SogmPlanner(SogmOptions options = {});

  std::string_view name() const override { return options_.name; }
  double period_s() const override { return options_.period_s; }
  // The vehicle radius (occupancy inflation and corridors).
  void set_context(const PlannerContext& context) override;
  void reset(std::uint64_t seed) override;
  PlanResult plan(const PlanRequest& request) override;

  // Options in use.
  const SogmOptions& options() const { return options_; }
  // Consecutive failures so far.
  int failures() const { return failures_; }

 private:
  // One replan attempt; fills result on success and returns true.
  bool replan(const PlanRequest& request, PlanResult* result, std::string* why) const;

  SogmOptions options_;
  int failures_ = 0;
  PlannerMode mode_ = PlannerMode::kIdle;
};

// A brake-to-rest trajectory from `start` (one quintic matching its p, v, a; rest at
// start.p + v T / 2, clamped into `bounds` unless they are empty; T from max(0.5, 1.875 |v| / a_max)
// grown x1.25 until the sampled acceleration keeps kHandOverTolerance x max_accel_mps2, at most
// 12 rounds, the last returned): the emergency hover, and the stop after every corridor trajectory.
PiecewisePolynomial BrakeToRest(const State& start, double max_accel_mps2, const Aabb& bounds);

}  // namespace spot::sogm
