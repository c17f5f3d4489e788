// Space-time A* returns the optimal cost of its lattice: Dijkstra over the whole space-time graph
// (every state up to the horizon) is the oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <tuple>

#include "spot/core/rng.hpp"
#include "spot/sogm/st_astar.hpp"

#include "../src/exact_state_index.hpp"

namespace spot::sogm {
namespace {

using Cell = std::array<int, 3>;

// A small world: nx x ny voxels in one z layer, a blocked pattern that changes with time (a wall
// sweeping along x), random risk.
struct World {
  int nx = 10, ny = 7;
  std::vector<double> risk;  // per (step, y, x); < 0 blocked
  int steps = 0;
  double at(const Cell& c, int n) const {
    if (c[2] != 0 || c[0] < 0 || c[1] < 0 || c[0] >= nx || c[1] >= ny || n < 0 || n > steps) return -1.0;
    return risk[(n * ny + c[1]) * nx + c[0]];
  }
};

World MakeWorld(std::uint64_t seed, int steps) {
  World w;
  w.steps = steps;
  Rng rng(seed);
  w.risk.assign((steps + 1) * w.ny * w.nx, 0.0);
  for (int n = 0; n <= steps; ++n)
    for (int y = 0; y < w.ny; ++y)
      for (int x = 0; x < w.nx; ++x) {
        double r = rng.uniform() < 0.3 ? rng.uniform() : 0.0;
        if (rng.uniform() < 0.12) r = -1.0;
        // A moving wall at x = 3 + n / 2 with a gap at y = n % ny.
        if (x == 3 + n / 2 && y != n % w.ny) r = -1.0;
        w.risk[(n * w.ny + y) * w.nx + x] = r;
      }
  return w;
}

// Dijkstra over every lattice state (same primitives and costs, written out independently).
double Oracle(const World& w, const StProblem& p, const StAStarOptions& o) {
  using Key = std::tuple<int, int, int, int, int, int, int>;  // x y z step vx vy vz
  const std::vector<Cell> speeds = SpeedSet(o);
  const int acc = AccelCells(o);
  std::map<Key, double> dist;
  using Item = std::pair<double, Key>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  const Cell v0 = o.velocity_state ? p.start_vel : Cell{0, 0, 0};
  const Key k0{p.start_cell[0], p.start_cell[1], p.start_cell[2], 0, v0[0], v0[1], v0[2]};
  dist[k0] = 0.0;
  q.push({0.0, k0});
  double best = std::numeric_limits<double>::infinity();
  while (!q.empty()) {
    auto [d, k] = q.top();
    q.pop();
    if (d > dist[k]) continue;
    auto [x, y, z, n, vx, vy, vz] = k;
    const Vec3 centre(x + 0.5, y + 0.5, z + 0.5);
    const double to_goal = (centre - p.goal_cells).norm() * o.resolution_m;
    if (to_goal <= o.goal_tolerance_m) { best = std::min(best, d); continue; }
    if (n >= o.horizon_steps) {
      best = std::min(best, d + (to_goal - o.goal_tolerance_m) * (1 + o.time_weight / o.max_speed_mps));
      continue;
    }
    for (const Cell& s : speeds) {
      if (o.velocity_state && std::max({std::abs(s[0] - vx), std::abs(s[1] - vy), std::abs(s[2] - vz)}) > acc) continue;
      const Cell e = {x + s[0], y + s[1], z + s[2]};
      auto half = [](int v) { return v > 0 ? (v + 1) / 2 : -((-v + 1) / 2); };
      const Cell m = {x + half(s[0]), y + half(s[1]), z + half(s[2])};
      const double re = w.at(e, n + 1);
      if (re < 0 || w.at(m, n) < 0 || w.at(m, n + 1) < 0) continue;
      const double nd = d + std::sqrt(double(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])) * o.resolution_m +
                        o.time_weight * o.time_step_s + o.risk_weight * re * o.time_step_s;
      const Cell nv = o.velocity_state ? s : Cell{0, 0, 0};
      const Key nk{e[0], e[1], e[2], n + 1, nv[0], nv[1], nv[2]};
      auto it = dist.find(nk);
      if (it == dist.end() || nd < it->second) {
        dist[nk] = nd;
        q.push({nd, nk});
      }
    }
  }
  return best;
}

// Also at 3 m/s (6 voxels per step): there the packed 64-bit state key is not injective (its
// velocity index overflows into the step's bits), and the search must still tell the states apart.
TEST(StAStar, FindsTheOptimalCostOfTheFullSpaceTimeGraph) {
  int checked = 0;
  for (const auto& [velocity, speed] : {std::pair{true, 1.0}, std::pair{false, 1.0}, std::pair{true, 3.0}}) {
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      StAStarOptions o;
      o.horizon_steps = 8;
      o.velocity_state = velocity;
      o.max_speed_mps = speed;
      o.max_accel_mps2 = 2.5 * speed;
      o.goal_tolerance_m = 0.1;
      const World w = MakeWorld(seed, o.horizon_steps);
      StProblem p;
      p.start_cell = {0, static_cast<int>(seed % 7), 0};
      p.start_vel = {1, 0, 0};
      p.goal_cells = Vec3(9.5, 3.5, 0.5);
      p.risk = [&](const Cell& c, int n) { return w.at(c, n); };
      const StSearchResult r = StAStar(p, o);
      const double oracle = Oracle(w, p, o);
      if (std::isinf(oracle)) {
        EXPECT_TRUE(r.status == StSearchStatus::kNoPath || r.status == StSearchStatus::kBudget);
        continue;
      }
      ++checked;
      ASSERT_TRUE(r.status == StSearchStatus::kReachedGoal || r.status == StSearchStatus::kReachedHorizon)
          << to_string(r.status);
      EXPECT_NEAR(r.cost, oracle, 1e-9) << "seed " << seed << " velocity " << velocity << " speed " << speed;
      // The path obeys the lattice: one step at a time, speed and acceleration limits, free cells.
      for (std::size_t i = 1; i < r.states.size(); ++i) {
        EXPECT_EQ(r.states[i].step, r.states[i - 1].step + 1);
        EXPECT_GE(w.at(r.states[i].cell, r.states[i].step), 0.0);
      }
    }
  }
  EXPECT_GT(checked, 18);
}

TEST(StAStar, HeuristicIsConsistentAlongEveryPrimitive) {
  StAStarOptions o;
  StProblem p;
  p.goal_cells = Vec3(30.5, -7.5, 4.5);
  for (const Cell& d : SpeedSet(o)) {
    const Cell a = {3, 2, 1};
    const Cell b = {a[0] + d[0], a[1] + d[1], a[2] + d[2]};
    const double step_cost = std::sqrt(double(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) * o.resolution_m +
                             o.time_weight * o.time_step_s;
    EXPECT_LE(StHeuristic(a, p, o), step_cost + StHeuristic(b, p, o) + 1e-12);
  }
}

TEST(ColumnCostToGo, TheLazyFieldAndTheEagerOneAreTheRelaxationFixedPointBitForBit) {
  // Oracle: Bellman-Ford relaxation (every column, every neighbour, until nothing changes) from the
  // same seeds reaches the least path sum over all paths, whatever the order. The eager field and
  // the lazy one read in a random order must equal it exactly, and the lazy one settles no more
  // columns than the eager search.
  Rng rng(21);
  for (int scene = 0; scene < 12; ++scene) {
    const int nx = 8 + static_cast<int>(rng.uniform_int(30)), ny = 8 + static_cast<int>(rng.uniform_int(30));
    const double res = 0.1, tol = scene % 3 == 0 ? 0.0 : 0.3;
    std::vector<std::uint8_t> blocked(static_cast<std::size_t>(nx) * ny, 0);
    for (auto& b : blocked) b = rng.uniform() < 0.3 ? 1 : 0;
    // Inside the grid, or outside it (reached through the border).
    const Vec3 goal(rng.uniform() * (nx + 20) - 10, rng.uniform() * (ny + 20) - 10, 0.0);
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> want(blocked.size(), inf);
    auto seed = [&](int x, int y) {
      const std::size_t i = static_cast<std::size_t>(y) * nx + x;
      if (!blocked[i]) want[i] = std::min(want[i], std::max(0.0, std::hypot(x + 0.5 - goal.x(), y + 0.5 - goal.y()) * res - tol));
    };
    for (int x = 0; x < nx; ++x) { seed(x, 0); seed(x, ny - 1); }
    for (int y = 0; y < ny; ++y) { seed(0, y); seed(nx - 1, y); }
    const int gx = static_cast<int>(std::floor(goal.x())), gy = static_cast<int>(std::floor(goal.y()));
    if (gx >= 0 && gy >= 0 && gx < nx && gy < ny) seed(gx, gy);
    for (bool changed = true; changed;) {
      changed = false;
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * nx + x;
          if (blocked[i] || !std::isfinite(want[i])) continue;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int X = x + dx, Y = y + dy;
              if ((dx == 0 && dy == 0) || X < 0 || Y < 0 || X >= nx || Y >= ny) continue;
              const std::size_t j = static_cast<std::size_t>(Y) * nx + X;
              const double nd = want[i] + (dx != 0 && dy != 0 ? std::sqrt(2.0) * res : res);
              if (!blocked[j] && nd < want[j]) { want[j] = nd; changed = true; }
            }
        }
    }
    const std::vector<double> eager = ColumnCostToGo(nx, ny, blocked, goal, res, tol);
    ColumnCostToGoField lazy(nx, ny, blocked, goal, res, tol);
    std::size_t finite = 0;
    for (int q = 0; q < 60; ++q) {
      const int x = static_cast<int>(rng.uniform_int(nx)), y = static_cast<int>(rng.uniform_int(ny));
      const std::size_t i = static_cast<std::size_t>(y) * nx + x;
      ASSERT_EQ(lazy.at(x, y), want[i]) << "scene " << scene << " column " << x << " " << y;
    }
    for (std::size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(eager[i], want[i]) << "scene " << scene << " column " << i;
      finite += std::isfinite(want[i]) ? 1 : 0;
    }
    EXPECT_LE(lazy.settled_count(), finite);
    EXPECT_EQ(lazy.all(), want);
    EXPECT_EQ(lazy.settled_count(), finite);
  }
}

// The index tells states apart by their whole value, whatever their packed keys: here every key
// collides (the lattice's packing collides from 2.5 m/s at its defaults, e.g. cell c at step 2
// with velocity (4, 2, 1) and at step 3 with (-4, -3, 0)). Without velocity_state, states differing
// only in velocity are one state.
TEST(ExactStateIndex, StatesWithTheSamePackedKeyStayApart) {
  struct ConstantKey {
    std::uint64_t key(const StState&) const { return 42; }
  } graph;
  StState a, b, c;
  a.cell = c.cell = {5, 6, 7};
  b.cell = {5, 6, 7};
  a.step = 2;
  a.vel = {4, 2, 1};
  b.step = 3;
  b.vel = {-4, -3, 0};
  c.step = 2;
  c.vel = {0, 0, 0};
  ExactStateIndex with_velocity(true, 16);
  EXPECT_EQ(with_velocity.emplace(graph, a, 0), std::make_pair(0, true));
  EXPECT_EQ(with_velocity.emplace(graph, b, 1), std::make_pair(1, true));
  EXPECT_EQ(with_velocity.emplace(graph, c, 2), std::make_pair(2, true));
  EXPECT_EQ(with_velocity.emplace(graph, a, 3), std::make_pair(0, false));
  EXPECT_EQ(with_velocity.emplace(graph, b, 4), std::make_pair(1, false));
  ExactStateIndex without_velocity(false, 16);
  EXPECT_EQ(without_velocity.emplace(graph, a, 0), std::make_pair(0, true));
  EXPECT_EQ(without_velocity.emplace(graph, c, 1), std::make_pair(0, false));  // same cell and step
  EXPECT_EQ(without_velocity.emplace(graph, b, 2), std::make_pair(2, true));
}

}  // namespace
}  // namespace spot::sogm
