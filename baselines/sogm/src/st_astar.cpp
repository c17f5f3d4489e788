// Kinodynamic space-time A* on the shared search core (spot/core/astar.hpp): states are interned
// through 64-bit keys (the lattice is far too large to allocate: voxels x steps x velocities); a
// terminal state (near the goal or at the horizon) closes the search through the core's virtual
// goal with its terminal cost.
#include "spot/sogm/st_astar.hpp"

#include "exact_state_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "spot/core/astar.hpp"

namespace spot::sogm {
namespace {

using Cell = std::array<int, 3>;

}  // namespace

const char* to_string(StSearchStatus s) {
  switch (s) {
    case StSearchStatus::kReachedGoal: return "reached_goal";
    case StSearchStatus::kReachedHorizon: return "reached_horizon";
    case StSearchStatus::kBudget: return "budget";
    case StSearchStatus::kNoPath: return "no_path";
  }
  return "?";
}

std::vector<Cell> SpeedSet(const StAStarOptions& o) {
  const double reach = o.max_speed_mps * o.time_step_s / o.resolution_m + 1e-9;
  const int m = static_cast<int>(std::floor(reach));
  std::vector<Cell> out;
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        if (x * x + y * y + z * z <= reach * reach) out.push_back({x, y, z});
  return out;
}

int AccelCells(const StAStarOptions& o) {
  return std::max(1, static_cast<int>(std::floor(o.max_accel_mps2 * o.time_step_s * o.time_step_s / o.resolution_m + 1e-9)));
}

double StHeuristic(const Cell& c, const StProblem& p, const StAStarOptions& o) {
  const Vec3 q(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
  double d = std::max(0.0, (q - p.goal_cells).norm() * o.resolution_m - o.goal_tolerance_m);
  if (p.cost_to_go_m) {
    // The field is a lower bound on the free-path length; never below the straight line.
    const double f = p.cost_to_go_m(c);
    if (std::isfinite(f)) d = std::max(d, f);
    else d += 1e3;  // enclosed: reachable only if the obstacles move
  }
  return d * (1.0 + o.time_weight / o.max_speed_mps);
}

std::vector<double> ColumnCostToGo(int nx, int ny, const std::vector<std::uint8_t>& blocked, const Vec3& goal_cells,
                                   double resolution_m, double goal_tolerance_m) {
  ColumnCostToGoField field(nx, ny, blocked, goal_cells, resolution_m, goal_tolerance_m);
  return field.all();
}

ColumnCostToGoField::ColumnCostToGoField(int nx, int ny, const std::vector<std::uint8_t>& blocked,
                                         const Vec3& goal_cells, double resolution_m, double goal_tolerance_m)
    : nx_(std::max(0, nx)), ny_(std::max(0, ny)), blocked_(blocked), goal_cells_(goal_cells), res_(resolution_m),
      tol_(goal_tolerance_m), diag_(std::sqrt(2.0) * resolution_m),
      dist_(static_cast<std::size_t>(nx_) * ny_, std::numeric_limits<double>::infinity()),
      settled_(dist_.size(), 0) {
  if (nx_ == 0 || ny_ == 0 || blocked_.size() != dist_.size()) return;
  for (int x = 0; x < nx_; ++x) { seed(x, 0); seed(x, ny_ - 1); }
  for (int y = 0; y < ny_; ++y) { seed(0, y); seed(nx_ - 1, y); }
  const int gx = static_cast<int>(std::floor(goal_cells_.x())), gy = static_cast<int>(std::floor(goal_cells_.y()));
  if (gx >= 0 && gy >= 0 && gx < nx_ && gy < ny_) seed(gx, gy);
}

void ColumnCostToGoField::seed(int x, int y) {
  const int i = y * nx_ + x;
  if (blocked_[static_cast<std::size_t>(i)]) return;
  const double dx = x + 0.5 - goal_cells_.x(), dy = y + 0.5 - goal_cells_.y();
  const double d = std::max(0.0, std::hypot(dx, dy) * res_ - tol_);
  if (d < dist_[static_cast<std::size_t>(i)]) {
    dist_[static_cast<std::size_t>(i)] = d;
    open_.push({d, i});
  }
}

bool ColumnCostToGoField::step() {
  while (!open_.empty()) {
    const auto [d, i] = open_.top();
    open_.pop();
    if (d > dist_[static_cast<std::size_t>(i)]) continue;  // a stale entry
    settled_[static_cast<std::size_t>(i)] = 1;
    ++settled_count_;
    const int x = i % nx_, y = i / nx_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int X = x + dx, Y = y + dy;
        if (X < 0 || Y < 0 || X >= nx_ || Y >= ny_) continue;
        const std::size_t j = static_cast<std::size_t>(Y) * nx_ + X;
        if (blocked_[j]) continue;
        const double nd = d + (dx != 0 && dy != 0 ? diag_ : res_);
        if (nd < dist_[j]) {
          dist_[j] = nd;
          open_.push({nd, static_cast<int>(j)});
        }
      }
    return true;
  }
  return false;
}

double ColumnCostToGoField::at(int x, int y) {
  const std::size_t i = static_cast<std::size_t>(y) * nx_ + x;
  if (blocked_.size() != dist_.size() || blocked_[i]) return std::numeric_limits<double>::infinity();
  while (!settled_[i] && step()) {
  }
  return dist_[i];
}

const std::vector<double>& ColumnCostToGoField::all() {
  while (step()) {
  }
  return dist_;
}

namespace {

// The lattice of StAStar (the core's Graph).
class Lattice {
 public:
  using State = StState;
  Lattice(const StProblem& problem, const StAStarOptions& o)
      : problem_(problem), o_(o), speeds_(SpeedSet(o)),
        m_(static_cast<int>(std::floor(o.max_speed_mps * o.time_step_s / o.resolution_m + 1e-9))),
        base_(2 * m_ + 1), acc_(AccelCells(o)), eps_(std::max(1.0, o.heuristic_weight)) {}

  // Largest displacement per axis [voxels per step].
  int max_cells() const { return m_; }

  std::uint64_t key(const StState& s) const {
    constexpr std::uint64_t kOff = 1 << 15;
    const std::uint64_t cell = ((std::uint64_t(s.cell[0] + kOff) & 0xffff) << 32) |
                               ((std::uint64_t(s.cell[1] + kOff) & 0xffff) << 16) |
                               (std::uint64_t(s.cell[2] + kOff) & 0xffff);
    const std::uint64_t vi = o_.velocity_state
                                 ? std::uint64_t(((s.vel[0] + m_) * base_ + (s.vel[1] + m_)) * base_ + (s.vel[2] + m_))
                                 : 0;
    return (cell << 16) ^ (std::uint64_t(s.step) << 10) ^ vi;
  }
  bool near_goal(const Cell& c) const {
    const Vec3 q(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
    return (q - problem_.goal_cells).norm() * o_.resolution_m <= o_.goal_tolerance_m;
  }
  double heuristic(const StState& s) const { return eps_ * StHeuristic(s.cell, problem_, o_); }
  // Near the goal: done (cost 0); at the horizon: the unweighted heuristic finishes it.
  bool terminal(const StState& s, double* cost) const {
    const bool at_goal = near_goal(s.cell);
    if (!at_goal && s.step < o_.horizon_steps) return false;
    *cost = at_goal ? 0.0 : StHeuristic(s.cell, problem_, o_);
    return true;
  }
  // Moves are checked in expand (the middle voxel belongs to the move, not to the state).
  bool admit(const StState&) const { return true; }
  template <typename Emit>
  void expand(const StState& s, double g, Emit&& emit) const {
    for (const Cell& d : speeds_) {
      if (o_.velocity_state &&
          std::max({std::abs(d[0] - s.vel[0]), std::abs(d[1] - s.vel[1]), std::abs(d[2] - s.vel[2])}) > acc_)
        continue;
      const Cell end = {s.cell[0] + d[0], s.cell[1] + d[1], s.cell[2] + d[2]};
      // Middle voxel of the move (rounded away from the start).
      const Cell mid = {s.cell[0] + (d[0] > 0 ? (d[0] + 1) / 2 : -((-d[0] + 1) / 2)),
                        s.cell[1] + (d[1] > 0 ? (d[1] + 1) / 2 : -((-d[1] + 1) / 2)),
                        s.cell[2] + (d[2] > 0 ? (d[2] + 1) / 2 : -((-d[2] + 1) / 2))};
      const double r_end = problem_.risk(end, s.step + 1);
      if (r_end < 0.0 || problem_.risk(mid, s.step) < 0.0 || problem_.risk(mid, s.step + 1) < 0.0) continue;
      const double len = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) * o_.resolution_m;
      StState ns;
      ns.cell = end;
      ns.step = s.step + 1;
      ns.vel = o_.velocity_state ? d : Cell{0, 0, 0};
      emit(ns, g + len + o_.time_weight * o_.time_step_s + o_.risk_weight * r_end * o_.time_step_s);
    }
  }

 private:
  const StProblem& problem_;
  const StAStarOptions& o_;
  const std::vector<Cell> speeds_;
  const int m_, base_, acc_;
  const double eps_;
};

}  // namespace

StSearchResult StAStar(const StProblem& problem, const StAStarOptions& o) {
  StSearchResult result;
  const Lattice lattice(problem, o);
  const int m = lattice.max_cells();
  StState s0;
  s0.cell = problem.start_cell;
  s0.vel = o.velocity_state ? problem.start_vel : Cell{0, 0, 0};
  for (int k = 0; k < 3; ++k) s0.vel[k] = std::clamp(s0.vel[k], -m, m);
  AStarCoreOptions core;
  core.max_expansions = o.max_expansions;
  core.reserve_states = 1 << 14;
  ExactStateIndex index(o.velocity_state, core.reserve_states);
  const AStarOutcome<StState> search = AStarSearch(s0, lattice, core, index);
  result.expansions = search.expansions;
  int end = search.terminal;
  if (end >= 0) {
    const Cell& cell = search.nodes[end].state.cell;
    result.status = lattice.near_goal(cell) ? StSearchStatus::kReachedGoal : StSearchStatus::kReachedHorizon;
    result.cost = search.nodes[end].g + (result.status == StSearchStatus::kReachedGoal ? 0.0 : StHeuristic(cell, problem, o));
  } else if (search.best != 0) {
    end = search.best;
    result.status = StSearchStatus::kBudget;
    result.cost = search.nodes[end].g + search.best_h;
  } else {
    result.status = StSearchStatus::kNoPath;
    return result;
  }
  result.states = search.path_to(end);
  return result;
}

}  // namespace spot::sogm
