// Kinodynamic space-time A*. States are interned in a hash map (the lattice is far too large to
// allocate: voxels x steps x velocities); the open list is a binary heap with deterministic ties.
// A virtual goal node closes the search: expanding a terminal state pushes the virtual goal with
// the terminal cost, and the search ends when the virtual goal is popped.
#include "spot/sogm/st_astar.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <limits>
#include <unordered_map>

namespace spot::sogm {
namespace {

using Cell = std::array<int, 3>;

struct Node {
  StState s;
  double g;
  int parent;
  bool closed;
};

struct Entry {
  double f, h;
  std::int64_t seq;
  int node;  // -1: the virtual goal
  int via;   // for the virtual goal: the terminal node
  bool operator>(const Entry& o) const {
    if (f != o.f) return f > o.f;
    if (h != o.h) return h > o.h;
    return seq > o.seq;
  }
};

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
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(static_cast<std::size_t>(nx) * ny, inf);
  if (nx <= 0 || ny <= 0 || blocked.size() != dist.size()) return dist;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto straight = [&](int x, int y) {
    const double dx = x + 0.5 - goal_cells.x(), dy = y + 0.5 - goal_cells.y();
    return std::max(0.0, std::hypot(dx, dy) * resolution_m - goal_tolerance_m);
  };
  auto seed = [&](int x, int y) {
    const int i = y * nx + x;
    if (blocked[i]) return;
    const double d = straight(x, y);
    if (d < dist[i]) { dist[i] = d; open.push({d, i}); }
  };
  for (int x = 0; x < nx; ++x) { seed(x, 0); seed(x, ny - 1); }
  for (int y = 0; y < ny; ++y) { seed(0, y); seed(nx - 1, y); }
  const int gx = static_cast<int>(std::floor(goal_cells.x())), gy = static_cast<int>(std::floor(goal_cells.y()));
  if (gx >= 0 && gy >= 0 && gx < nx && gy < ny) seed(gx, gy);
  const double diag = std::sqrt(2.0) * resolution_m;
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    const int x = i % nx, y = i / nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int X = x + dx, Y = y + dy;
        if (X < 0 || Y < 0 || X >= nx || Y >= ny) continue;
        const int j = Y * nx + X;
        if (blocked[j]) continue;
        const double nd = d + (dx != 0 && dy != 0 ? diag : resolution_m);
        if (nd < dist[j]) { dist[j] = nd; open.push({nd, j}); }
      }
  }
  return dist;
}

StSearchResult StAStar(const StProblem& problem, const StAStarOptions& o) {
  StSearchResult result;
  const std::vector<Cell> speeds = SpeedSet(o);
  const int m = static_cast<int>(std::floor(o.max_speed_mps * o.time_step_s / o.resolution_m + 1e-9));
  const int base = 2 * m + 1;
  const int acc = AccelCells(o);
  auto pack = [&](const StState& s) {
    constexpr std::uint64_t kOff = 1 << 15;
    const std::uint64_t cell = ((std::uint64_t(s.cell[0] + kOff) & 0xffff) << 32) |
                               ((std::uint64_t(s.cell[1] + kOff) & 0xffff) << 16) |
                               (std::uint64_t(s.cell[2] + kOff) & 0xffff);
    const std::uint64_t vi = o.velocity_state
                                 ? std::uint64_t(((s.vel[0] + m) * base + (s.vel[1] + m)) * base + (s.vel[2] + m))
                                 : 0;
    return (cell << 16) ^ (std::uint64_t(s.step) << 10) ^ vi;
  };
  auto near_goal = [&](const Cell& c) {
    const Vec3 q(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
    return (q - problem.goal_cells).norm() * o.resolution_m <= o.goal_tolerance_m;
  };

  std::vector<Node> nodes;
  std::unordered_map<std::uint64_t, int> index;
  index.reserve(1 << 14);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::int64_t seq = 0;
  StState s0;
  s0.cell = problem.start_cell;
  s0.vel = o.velocity_state ? problem.start_vel : Cell{0, 0, 0};
  for (int k = 0; k < 3; ++k) s0.vel[k] = std::clamp(s0.vel[k], -m, m);
  nodes.push_back({s0, 0.0, -1, false});
  index.emplace(pack(s0), 0);
  const double eps = std::max(1.0, o.heuristic_weight);
  const double h0 = eps * StHeuristic(s0.cell, problem, o);
  open.push({h0, h0, seq++, 0, -1});
  int best = 0;
  double best_h = h0;
  int terminal = -1;
  while (!open.empty()) {
    const Entry e = open.top();
    open.pop();
    if (e.node < 0) {
      terminal = e.via;
      break;
    }
    if (nodes[e.node].closed) continue;
    nodes[e.node].closed = true;
    const StState s = nodes[e.node].s;
    const double g = nodes[e.node].g;
    if (e.h < best_h) { best_h = e.h; best = e.node; }
    const bool at_goal = near_goal(s.cell);
    if (at_goal || s.step >= o.horizon_steps) {
      const double term = at_goal ? 0.0 : StHeuristic(s.cell, problem, o);
      open.push({g + term, 0.0, seq++, -1, e.node});
      continue;
    }
    if (result.expansions >= o.max_expansions) break;
    ++result.expansions;
    for (const Cell& d : speeds) {
      if (o.velocity_state &&
          std::max({std::abs(d[0] - s.vel[0]), std::abs(d[1] - s.vel[1]), std::abs(d[2] - s.vel[2])}) > acc)
        continue;
      const Cell end = {s.cell[0] + d[0], s.cell[1] + d[1], s.cell[2] + d[2]};
      // Middle voxel of the move (rounded away from the start).
      const Cell mid = {s.cell[0] + (d[0] > 0 ? (d[0] + 1) / 2 : -((-d[0] + 1) / 2)),
                        s.cell[1] + (d[1] > 0 ? (d[1] + 1) / 2 : -((-d[1] + 1) / 2)),
                        s.cell[2] + (d[2] > 0 ? (d[2] + 1) / 2 : -((-d[2] + 1) / 2))};
      const double r_end = problem.risk(end, s.step + 1);
      if (r_end < 0.0 || problem.risk(mid, s.step) < 0.0 || problem.risk(mid, s.step + 1) < 0.0) continue;
      const double len = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) * o.resolution_m;
      const double ng = g + len + o.time_weight * o.time_step_s + o.risk_weight * r_end * o.time_step_s;
      StState ns;
      ns.cell = end;
      ns.step = s.step + 1;
      ns.vel = o.velocity_state ? d : Cell{0, 0, 0};
      auto [it, inserted] = index.emplace(pack(ns), static_cast<int>(nodes.size()));
      if (inserted) {
        nodes.push_back({ns, ng, e.node, false});
      } else {
        Node& n = nodes[it->second];
        if (n.closed || ng >= n.g) continue;
        n.g = ng;
        n.parent = e.node;
      }
      const double h = eps * StHeuristic(end, problem, o);
      open.push({ng + h, h, seq++, it->second, -1});
    }
  }
  int end = terminal;
  if (end >= 0) {
    result.status = near_goal(nodes[end].s.cell) ? StSearchStatus::kReachedGoal : StSearchStatus::kReachedHorizon;
    result.cost = nodes[end].g + (result.status == StSearchStatus::kReachedGoal ? 0.0 : StHeuristic(nodes[end].s.cell, problem, o));
  } else if (best != 0) {
    end = best;
    result.status = StSearchStatus::kBudget;
    result.cost = nodes[end].g + best_h;
  } else {
    result.status = StSearchStatus::kNoPath;
    return result;
  }
  for (int i = end; i >= 0; i = nodes[i].parent) result.states.push_back(nodes[i].s);
  std::reverse(result.states.begin(), result.states.end());
  return result;
}

}  // namespace spot::sogm
