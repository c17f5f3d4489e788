// SOGM baseline planner: prediction, space-time search, time-indexed corridor, minimum snap.
//
// Reasons:
// * Polytopes are built among the body voxels (not the inflated ones) with the robot radius, as
//   CIRI expects points plus a radius; the search uses the inflated layers.
// * A segment's obstacles are the union of the layers its time window touches, so a polytope is
//   free of every predicted obstacle position during the time the trajectory spends in it.
// * When a seed segment meets an obstacle (the lattice path bends around it within the segment),
//   the segment is split at its middle lattice state, down to single steps.
// * The corridor stops after corridor_horizon_s: the plan is replaced every 0.5 s, which keeps
//   the optimisation small; the trajectory ends at the lattice's velocity there, followed by a
//   stop to rest (CorridorTrajectory).
#include "spot/sogm/sogm_planner.hpp"

#include <algorithm>
#include <cmath>

#include "spot/core/dynamic_limits.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/minco/traj_opt.hpp"

namespace spot::sogm {

namespace {
// Optimisation rounds with the dynamics penalty 30x stiffer each (and twice the evaluations), then
// duration stretching: rounds and factor per round (1.25^3 = 1.95x).
constexpr int kStiffRounds = 3;
constexpr int kStretchRounds = 3;
constexpr double kStretchFactor = 1.25;
}  // namespace

PiecewisePolynomial BrakeToRest(const State& start, double max_accel_mps2, const Aabb& bounds) {
  const double speed = start.v.norm();
  double T = std::max(0.5, 1.875 * speed / std::max(max_accel_mps2, 1e-3));
  PiecewisePolynomial out;
  // The quintic's peak deceleration is 1.875 v / T from a start without acceleration; the start's
  // own acceleration adds to it, so T grows until the whole stop keeps the acceleration cap (the
  // speed never rises above the start's).
  for (int k = 0; k < 12; ++k, T *= 1.25) {
    State end;
    end.t_s = start.t_s + T;
    // A quintic from v to rest with zero end acceleration covers v T / 2; the rest point is kept
    // inside the planning volume (as SPOT's braking stop; the quintic may overshoot slightly).
    end.p = start.p + 0.5 * T * start.v;
    if ((bounds.hi.array() > bounds.lo.array()).all()) end.p = end.p.cwiseMax(bounds.lo).cwiseMin(bounds.hi);
    out = PiecewisePolynomial::QuinticBetween(start, end);
    if (SampledPeaks(out).accel_mps2 <= kHandOverTolerance * max_accel_mps2) break;
  }
  return out;
}

SogmPlanner::SogmPlanner(SogmOptions options) : options_(std::move(options)) {
  options_.occupancy.robot_radius_m = options_.robot_radius_m;
  options_.search.max_speed_mps = options_.max_speed_mps;
  options_.search.resolution_m = options_.occupancy.resolution_m;
  options_.search.time_step_s = options_.occupancy.time_step_s;
  options_.search.horizon_steps = static_cast<int>(std::lround(options_.occupancy.horizon_s / options_.occupancy.time_step_s));
}

void SogmPlanner::set_context(const PlannerContext& context) {
  options_.robot_radius_m = context.vehicle_radius_m;
  options_.occupancy.robot_radius_m = context.vehicle_radius_m;
}

void SogmPlanner::reset(std::uint64_t /*seed*/) {
  // Deterministic planner: nothing random.
  failures_ = 0;
  mode_ = PlannerMode::kIdle;
}

namespace {

// The stages of SogmPlanner::replan (sogm_planner.hpp, steps 2 to 4). Each returns false with
// *why set when the replan fails.

// Step 2: the kinodynamic space-time A* from the start state on the predicted grid. Cost-to-go
// around what blocks a whole column now and at the horizon (static obstacles; a mover's column is
// free at one of the two times): a lower bound on the free-path length.
StSearchResult SearchSpaceTime(const StOccupancyGrid& grid, const PlanRequest& req, const SogmOptions& o) {
  const State& start = req.start;
  const double res = o.occupancy.resolution_m;
  const double dt = o.occupancy.time_step_s;
  StProblem problem;
  problem.start_cell = grid.voxel_of(start.p);
  for (int k = 0; k < 3; ++k) problem.start_vel[k] = static_cast<int>(std::lround(start.v[k] * dt / res));
  // Goal in voxel units.
  const Vec3 g0 = grid.center_of({0, 0, 0}) - Vec3::Constant(0.5 * res);
  problem.goal_cells = (req.goal - g0) / res;
  const Aabb& bounds = req.bounds;
  problem.risk = [&](const std::array<int, 3>& c, int n) {
    if (!bounds.contains(grid.center_of(c))) return -1.0;
    const std::uint8_t v = grid.value(c, n);
    return v >= kInflated ? -1.0 : v / double(kMaxRisk);
  };
  const Voxel dims = grid.dims();
  std::vector<std::uint8_t> column_blocked(static_cast<std::size_t>(dims[0]) * dims[1], 0);
  const int last = grid.layers() - 1;
  for (int y = 0; y < dims[1]; ++y)
    for (int x = 0; x < dims[0]; ++x) {
      bool all = true;
      for (int z = 0; z < dims[2] && all; ++z) all = grid.blocked({x, y, z}, 0) && grid.blocked({x, y, z}, last);
      column_blocked[static_cast<std::size_t>(y) * dims[0] + x] = all ? 1 : 0;
    }
  // Settled on demand: the search reads the columns around the vehicle, not the far side.
  ColumnCostToGoField to_go(dims[0], dims[1], column_blocked, problem.goal_cells, res, o.search.goal_tolerance_m);
  problem.cost_to_go_m = [&](const std::array<int, 3>& c) {
    return to_go.at(std::clamp(c[0], 0, dims[0] - 1), std::clamp(c[1], 0, dims[1] - 1));
  };
  return StAStar(problem, o.search);
}

// Step 3: the time-indexed corridor over the lattice path's first corridor_horizon_s: segments
// [i, j] of at most segment_steps lattice steps, split at their middle step when CIRI says the seed
// collides; each polytope is built among the layers its time window touches. `breaks` receives the
// lattice steps where the polytopes meet (0 first).
bool TimeIndexedCorridor(const StOccupancyGrid& grid, const std::vector<PathNode>& nodes, const SogmOptions& o,
                         const Aabb& bounds, Corridor* corridor, std::vector<int>* breaks, std::string* why) {
  const double dt = o.occupancy.time_step_s;
  const int max_step = std::min<int>(static_cast<int>(nodes.size()) - 1,
                                     static_cast<int>(std::lround(o.corridor_horizon_s / dt)));
  CorridorOptions co;
  co.robot_radius_m = o.robot_radius_m;
  co.iterations = o.ciri_iterations;
  co.box_margin_m = o.corridor_bound_m;
  co.clip_to_bounds = true;
  co.bounds = bounds;
  *breaks = {0};
  std::vector<std::pair<int, int>> todo;
  for (int i = 0; i < max_step; i += o.segment_steps) todo.push_back({i, std::min(max_step, i + o.segment_steps)});
  std::reverse(todo.begin(), todo.end());
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    const Vec3 a = nodes[i].p, b = nodes[j].p;
    const Aabb box = SeedBox(a, b, co);
    // Layers touched by [t_i, t_j] (each layer is swept over +- dt/2 around its time).
    const std::vector<Vec3> pts = grid.obstacle_points(box, i, j);
    PolytopeResult pr = BuildPolytope(a, b, pts, box, co);
    if (pr.status == CorridorStatus::kSeedInCollision && j - i > 1) {
      const int m = (i + j) / 2;
      todo.push_back({m, j});
      todo.push_back({i, m});
      continue;
    }
    if (pr.status != CorridorStatus::kSuccess) {
      if (corridor->empty()) {
        *why = std::string("corridor: ") + to_string(pr.status);
        return false;
      }
      break;  // keep the corridor built so far
    }
    pr.polytope.t_begin_s = nodes[i].t_s;
    pr.polytope.t_end_s = nodes[j].t_s;
    corridor->push_back(pr.polytope);
    breaks->push_back(j);
  }
  return true;
}

// Step 4: the minimum-snap trajectory through the corridor, durations from the lattice, ending
// with the lattice velocity (the plan is replaced long before its end, and forcing rest would make
// the trajectory outrun the lattice to catch up), then a stop to rest after the corridor's end
// (BrakeToRest from the end state, within the bounds): a replan that fails or comes late then
// leaves a reference that comes to rest, not one that holds the end position at zero velocity
// while the vehicle moves at the end speed. The limits are soft penalties in the optimiser:
// a result whose whole trajectory (stop included) is above the caps (spot::CheckFlyable,
// kHandOverTolerance) is optimised again with stiffer penalties; when that is not enough, the
// durations are stretched (the lattice's times are the corridor's time windows, so a stretched
// trajectory is accepted only when every sample of its corridor part, every 0.05 s, is free in the
// spatio-temporal occupancy grid at its own time, the same prediction the search used; the stop
// lies beyond the corridor and is not checked, stretched or not). Then the replan fails.
bool CorridorTrajectory(const StOccupancyGrid& grid, const State& start, const Aabb& bounds, const SogmOptions& o,
                        const std::vector<PathNode>& nodes, const StSearchResult& search, const Corridor& corridor,
                        const std::vector<int>& breaks, PlanResult* result, std::string* why) {
  const double res = o.occupancy.resolution_m;
  const double dt = o.occupancy.time_step_s;
  const double t0 = start.t_s;
  std::vector<double> durations;
  std::vector<Vec3> interior;
  for (std::size_t k = 1; k < breaks.size(); ++k) {
    durations.push_back(nodes[breaks[k]].t_s - nodes[breaks[k - 1]].t_s);
    if (k + 1 < breaks.size()) interior.push_back(nodes[breaks[k]].p);
  }
  State tail;
  tail.p = nodes[breaks.back()].p;
  const std::array<int, 3>& vend = search.states[breaks.back()].vel;
  tail.v = Vec3(vend[0], vend[1], vend[2]) * (res / dt);
  TrajOptOptions topt;
  topt.order = 4;
  topt.max_speed_mps = o.max_speed_mps;
  topt.max_accel_mps2 = o.max_accel_mps2;
  topt.max_evaluations = o.traj_max_evaluations;
  FlyabilityRules rules;
  rules.caps = DynamicLimits{o.max_speed_mps, o.max_accel_mps2};
  rules.max_corridor_violation_m = o.max_corridor_violation_m;
  auto free_in_grid = [&](const PiecewisePolynomial& tr) {
    for (double t = tr.t_begin(); t <= tr.t_end() + 1e-9; t += 0.05) {
      const Vec3 p = tr.position(std::min(t, tr.t_end()));
      if (!bounds.contains(p)) return false;
      const int layer = std::min(grid.layers() - 1, static_cast<int>(std::lround((t - t0) / dt)));
      if (grid.value(grid.voxel_of(p), layer) >= kInflated) return false;
    }
    return true;
  };
  std::vector<double> stretched = durations;
  for (int attempt = 0; attempt < kStiffRounds + kStretchRounds; ++attempt) {
    const bool stretching = attempt >= kStiffRounds;
    if (stretching)
      for (double& d : stretched) d *= kStretchFactor;
    TrajOptResult traj = OptimizeInCorridor(start, tail, corridor, stretching ? stretched : durations, interior, topt);
    result->work += traj.evaluations;
    const bool solver_ok = traj.status != TrajOptStatus::kInvalidInput && traj.status != TrajOptStatus::kNoVertices &&
                           traj.status != TrajOptStatus::kNumericalFailure;
    PiecewisePolynomial handed = traj.trajectory;
    if (solver_ok && !handed.empty() && handed.all_finite()) {
      const State end = handed.state(handed.t_end());
      if (end.v.norm() > 1e-9 || end.a.norm() > 1e-9)
        handed = Concatenate(handed, BrakeToRest(end, o.max_accel_mps2, bounds));
    }
    const FlyabilityCheck fly = CheckFlyable(handed, rules, solver_ok, traj.max_corridor_violation_m);
    if (!fly.ok() && fly.verdict != Flyability::kAboveCaps) {
      *why = std::string("trajectory: ") + to_string(traj.status) + " " + traj.message;
      return false;
    }
    const bool within = fly.ok();
    if (within && (!stretching || free_in_grid(traj.trajectory))) {
      result->trajectory = std::move(handed);
      return true;
    }
    if (attempt + 1 == kStiffRounds + kStretchRounds) {
      *why = within ? "trajectory: stretched in time, it meets a predicted obstacle"
                    : "trajectory: dynamic limits exceeded (" + std::to_string(fly.peaks.speed_mps) + " m/s, " +
                          std::to_string(fly.peaks.accel_mps2) + " m/s^2)";
      return false;
    }
    if (attempt + 1 < kStiffRounds) {
      topt.weight_dynamics *= 30.0;
      topt.max_evaluations *= 2;
    }
  }
  return false;  // not reached: the last attempt returns
}

}  // namespace

bool SogmPlanner::replan(const PlanRequest& req, PlanResult* result, std::string* why) const {
  const State& start = req.start;
  const double t0 = start.t_s;
  // The boxes were observed with the cloud (PlanRequest), before t0: predicted from there.
  const StOccupancyGrid grid(req.obstacles, req.cloud.stamp_s, req.cloud, t0, start.p, req.bounds.lo.z(),
                             req.bounds.hi.z(), options_.occupancy);
  const StSearchResult search = SearchSpaceTime(grid, req, options_);
  result->work += search.expansions;
  // A search that reached neither the goal nor the horizon is a failed replan (trapped or out of
  // budget), whatever partial path it has.
  if (search.states.size() < 2 || (search.status != StSearchStatus::kReachedGoal &&
                                   search.status != StSearchStatus::kReachedHorizon)) {
    *why = std::string("space-time A*: ") + to_string(search.status);
    return false;
  }
  // Lattice states to (p, t); the first is the exact start.
  std::vector<PathNode> nodes;
  for (std::size_t i = 0; i < search.states.size(); ++i) {
    PathNode n;
    n.p = i == 0 ? start.p : grid.center_of(search.states[i].cell);
    n.t_s = t0 + search.states[i].step * options_.occupancy.time_step_s;
    nodes.push_back(n);
  }
  Corridor corridor;
  std::vector<int> breaks;
  if (!TimeIndexedCorridor(grid, nodes, options_, req.bounds, &corridor, &breaks, why)) return false;
  if (!CorridorTrajectory(grid, start, req.bounds, options_, nodes, search, corridor, breaks, result, why))
    return false;
  result->path = nodes;
  result->corridor = corridor;
  result->message = to_string(search.status);
  return true;
}

PlanResult SogmPlanner::plan(const PlanRequest& request) {
  PlanResult result;
  auto enter = [&](PlannerMode m) {
    if (m != mode_) result.mode_switches.push_back(m);
    mode_ = m;
  };
  if (mode_ == PlannerMode::kIdle) enter(PlannerMode::kInitial);
  if ((request.measured.p - request.goal).norm() < options_.goal_reached_m && request.measured.v.norm() < 0.2) {
    enter(PlannerMode::kGoalReached);
    result.status = PlanStatus::kKeepTrajectory;
    result.mode = mode_;
    return result;
  }
  std::string why;
  if (replan(request, &result, &why)) {
    failures_ = 0;
    result.status = PlanStatus::kNewTrajectory;
    enter(PlannerMode::kIncremental);
  } else {
    ++failures_;
    result.message = why;
    if (failures_ >= options_.max_failures && mode_ != PlannerMode::kHover) {
      // Emergency hover: brake to rest where we are.
      result.status = PlanStatus::kNewTrajectory;
      result.trajectory = BrakeToRest(request.start, options_.max_accel_mps2, request.bounds);
      result.message = "emergency hover after " + std::to_string(failures_) + " failed replans: " + why;
      enter(PlannerMode::kHover);
    } else {
      result.status = PlanStatus::kNoSolution;
    }
  }
  result.mode = mode_;
  return result;
}

}  // namespace spot::sogm
