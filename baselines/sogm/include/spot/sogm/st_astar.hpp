// Kinodynamic space-time A* on a lattice (the front end of the wu2024ICRA baseline,
// docs/baselines.md "wu2024ICRA": "a risk-aware kinodynamic A* searches space-time, horizon 5 s").
//
// A state is (voxel, time step n, velocity d): d is the displacement in voxels per step of dt. A
// motion primitive moves from (c, n, d) to (c + d', n + 1, d') with
//   |d'| h <= vmax dt                       (speed limit; d' = 0 waits),
//   max_axis |d' - d| <= a_cells            (acceleration limit, a_cells = max(1, floor(amax dt^2 / h))),
// valid when the end and middle voxels are not blocked in the layers n and n + 1 (the occupancy
// layers are swept over their time step, so this check is conservative). Without the velocity
// state (velocity_state = false) every primitive in the speed set is allowed from every state.
// Edge cost: |d'| h + time_weight dt + risk_weight risk(end, n + 1) dt.
// Terminals: a state within goal_tolerance_m of the goal (cost 0 to finish), or at the horizon
// (n = horizon_steps; cost to finish = the heuristic, the usual receding-horizon terminal cost).
// Heuristic: max(0, |p - goal| - tolerance) (1 + time_weight / vmax): every step costs at least
// (1 + time_weight / vmax) times the distance it covers, so the heuristic is consistent and the
// first terminal popped is optimal for this graph (tested against Dijkstra over the whole graph).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

#include "spot/core/types.hpp"

namespace spot::sogm {

// Options of StAStar.
struct StAStarOptions {
  // Voxel edge h [m] and time step dt [s] of the lattice.
  double resolution_m = 0.1;
  double time_step_s = 0.2;
  // Steps to the horizon (5 s / 0.2 s).
  int horizon_steps = 25;
  // Speed and (per-axis) acceleration limits [m/s, m/s^2].
  double max_speed_mps = 1.0;
  double max_accel_mps2 = 2.5;
  // Keep the velocity in the state (kinodynamic) or not.
  bool velocity_state = true;
  // Cost per second of flight time [m/s] (a desired-speed weight as in SPOT's w).
  double time_weight = 0.5;
  // Cost per second spent in risk 1 [m/s].
  double risk_weight = 2.0;
  // A terminal is a state this close to the goal [m].
  double goal_tolerance_m = 0.25;
  // Heuristic inflation epsilon (weighted A*: cost within epsilon of the optimum; 1 = optimal).
  double heuristic_weight = 1.0;
  // Budget [expansions].
  int max_expansions = 120000;
};

// One state of the lattice.
struct StState {
  // Voxel.
  std::array<int, 3> cell = {0, 0, 0};
  // Time step (0 at the start).
  int step = 0;
  // Velocity [voxels per step].
  std::array<int, 3> vel = {0, 0, 0};
};

// What the search needs to know of the world.
struct StProblem {
  // Start voxel and velocity [voxels per step].
  std::array<int, 3> start_cell = {0, 0, 0};
  std::array<int, 3> start_vel = {0, 0, 0};
  // Goal position, in voxel units (continuous: the voxel centre of cell c is c + 0.5).
  Vec3 goal_cells = Vec3::Zero();
  // Occupancy value of voxel c in layer n: < 0 blocked, else the risk in [0, 1].
  std::function<double(const std::array<int, 3>&, int)> risk;
  // Optional lower bound on the distance from voxel c to the goal tolerance ball [m] around the
  // obstacles (e.g. ColumnCostToGo); empty: the straight-line distance. Used for the heuristic and
  // the horizon's terminal cost, so the receding horizon does not end in a pocket behind an
  // obstacle that the straight line runs into.
  std::function<double(const std::array<int, 3>&)> cost_to_go_m;
};

// Outcome of a search.
enum class StSearchStatus { kReachedGoal, kReachedHorizon, kBudget, kNoPath };
// Name of a status.
const char* to_string(StSearchStatus s);

// Result of StAStar.
struct StSearchResult {
  StSearchStatus status = StSearchStatus::kNoPath;
  // States from the start to the terminal (one per step).
  std::vector<StState> states;
  // Cost including the terminal cost.
  double cost = 0.0;
  // Expansions used.
  int expansions = 0;
};

// Displacements allowed by the speed limit [voxels per step], in a fixed order.
std::vector<std::array<int, 3>> SpeedSet(const StAStarOptions& options);
// Acceleration bound in voxels per step per step (>= 1).
int AccelCells(const StAStarOptions& options);
// The admissible heuristic of a voxel (see the file comment).
double StHeuristic(const std::array<int, 3>& cell, const StProblem& problem, const StAStarOptions& options);

// 2-D geodesic distance field for StProblem::cost_to_go_m: Dijkstra (8-connected) over an nx x ny
// grid of x-y columns of edge resolution_m from the goal (column units, continuous; voxel centre
// c + 0.5), through columns with blocked[y * nx + x] == 0. Columns on the grid's border (and the
// goal's column when inside) are seeded with their straight-line distance, so a goal outside the
// grid is reached through the border. A column blocked over the whole height cannot be crossed in
// 3-D either, so the field is a lower bound on the 3-D free-path length to the border or goal
// (up to the 8-connected metric's overestimate of at most 8 % of a diagonal-mixed straight run).
// Returned per column [m]; unreachable columns get +inf.
std::vector<double> ColumnCostToGo(int nx, int ny, const std::vector<std::uint8_t>& blocked, const Vec3& goal_cells,
                                   double resolution_m, double goal_tolerance_m);

// The same field, settled on demand: at(x, y) runs the Dijkstra search only until column (x, y)
// is settled (popped at its final distance) and keeps the search for the next call, so a planner
// that reads the columns near the vehicle does not pay for the far side of the grid. Every value
// equals ColumnCostToGo's bit for bit: a settled distance is the least fl-evaluated path sum, which
// does not depend on when the search pauses nor on how ties are popped. Not thread-safe (at()
// advances the search).
class ColumnCostToGoField {
 public:
  ColumnCostToGoField(int nx, int ny, const std::vector<std::uint8_t>& blocked, const Vec3& goal_cells,
                      double resolution_m, double goal_tolerance_m);
  // Field value of column (x, y), 0 <= x < nx, 0 <= y < ny [m]; +inf when unreachable or blocked.
  double at(int x, int y);
  // Every column's value (the search run to its end), y * nx + x [m].
  const std::vector<double>& all();
  // Columns settled so far (for tests and benchmarks).
  std::size_t settled_count() const { return settled_count_; }

 private:
  using Item = std::pair<double, int>;
  // Pop one entry and relax its neighbours; false when the search is over.
  bool step();
  void seed(int x, int y);

  int nx_ = 0, ny_ = 0;
  const std::vector<std::uint8_t>& blocked_;
  Vec3 goal_cells_;
  double res_ = 0.0, tol_ = 0.0, diag_ = 0.0;
  std::vector<double> dist_;
  std::vector<std::uint8_t> settled_;
  std::size_t settled_count_ = 0;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open_;
};

// Space-time A* from the start to the cheapest terminal.
StSearchResult StAStar(const StProblem& problem, const StAStarOptions& options = {});

}  // namespace spot::sogm
