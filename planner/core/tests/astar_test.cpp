// The generic A* core against an independent oracle: Dijkstra over the whole (small) graph, written
// here without the core, on random 3-D grids with random blocked cells and random per-cell step
// weights; plus terminal costs (the virtual goal) and the expansion budget.
#include "spot/core/astar.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

#include "spot/core/rng.hpp"

namespace spot {
namespace {

using Cell = std::array<int, 3>;

// A random n^3 grid: blocked cells and a weight >= 1 per cell (entering cell c costs the step's
// Euclidean length times weight(c)), 26-connected.
struct RandomGrid {
  int n = 0;
  std::vector<char> blocked;
  std::vector<double> weight;
  int id(const Cell& c) const { return (c[2] * n + c[1]) * n + c[0]; }
  bool inside(const Cell& c) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < n && c[1] < n && c[2] < n;
  }
  template <typename F>
  void neighbours(const Cell& c, F&& f) const {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Cell m = {c[0] + dx, c[1] + dy, c[2] + dz};
          if (!inside(m)) continue;
          f(m, std::sqrt(double(dx * dx + dy * dy + dz * dz)) * weight[id(m)]);
        }
  }
};

RandomGrid MakeGrid(Rng& rng, int n, double p_blocked) {
  RandomGrid g;
  g.n = n;
  g.blocked.resize(n * n * n);
  g.weight.resize(n * n * n);
  for (std::size_t i = 0; i < g.blocked.size(); ++i) {
    g.blocked[i] = rng.uniform() < p_blocked;
    g.weight[i] = 1.0 + 2.0 * rng.uniform();
  }
  return g;
}

// Oracle: Dijkstra from `start` over every passable cell; distances per cell id.
std::vector<double> Dijkstra(const RandomGrid& g, const Cell& start) {
  std::vector<double> d(g.blocked.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  d[g.id(start)] = 0.0;
  open.push({0.0, g.id(start)});
  while (!open.empty()) {
    // Plain locals, not a structured binding: a lambda may not capture one before C++20.
    const double dist = open.top().first;
    const int i = open.top().second;
    open.pop();
    if (dist > d[i]) continue;
    const Cell c = {i % g.n, (i / g.n) % g.n, i / (g.n * g.n)};
    g.neighbours(c, [&](const Cell& m, double w) {
      const int j = g.id(m);
      if (g.blocked[j] || dist + w >= d[j]) return;
      d[j] = dist + w;
      open.push({d[j], j});
    });
  }
  return d;
}

// The grid as the core's Graph: goal cells are terminals with a cost to finish; Euclidean
// heuristic to the nearest goal (consistent: weights >= 1), or none.
struct GridGraph {
  using State = Cell;
  const RandomGrid& g;
  std::vector<Cell> goals;
  std::vector<double> finish;  // terminal cost per goal
  bool use_heuristic = true;
  int admitted = 0;

  std::uint64_t key(const Cell& c) const { return static_cast<std::uint64_t>(g.id(c)); }
  double heuristic(const Cell& c) const {
    if (!use_heuristic) return 0.0;
    double h = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < goals.size(); ++k) {
      const double dx = c[0] - goals[k][0], dy = c[1] - goals[k][1], dz = c[2] - goals[k][2];
      h = std::min(h, std::sqrt(dx * dx + dy * dy + dz * dz) + finish[k]);
    }
    return h;
  }
  bool terminal(const Cell& c, double* cost) const {
    for (std::size_t k = 0; k < goals.size(); ++k)
      if (c == goals[k]) {
        *cost = finish[k];
        return true;
      }
    return false;
  }
  bool admit(const Cell& c) {
    ++admitted;
    return !g.blocked[g.id(c)];
  }
  template <typename Emit>
  void expand(const Cell& c, double cost, Emit&& emit) const {
    g.neighbours(c, [&](const Cell& m, double w) { emit(m, cost + w); });
  }
};

Cell RandomFreeCell(Rng& rng, const RandomGrid& g) {
  for (;;) {
    const Cell c = {int(rng.uniform_int(g.n)), int(rng.uniform_int(g.n)), int(rng.uniform_int(g.n))};
    if (!g.blocked[g.id(c)]) return c;
  }
}

// The returned path is a chain of grid moves through passable cells whose summed step costs are
// the terminal node's g.
void ExpectValidPath(const RandomGrid& g, const std::vector<Cell>& path, double g_end) {
  ASSERT_FALSE(path.empty());
  double sum = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const int dx = path[i][0] - path[i - 1][0], dy = path[i][1] - path[i - 1][1], dz = path[i][2] - path[i - 1][2];
    ASSERT_LE(std::max({std::abs(dx), std::abs(dy), std::abs(dz)}), 1);
    ASSERT_FALSE(g.blocked[g.id(path[i])]);
    sum += std::sqrt(double(dx * dx + dy * dy + dz * dz)) * g.weight[g.id(path[i])];
  }
  EXPECT_NEAR(sum, g_end, 1e-9);
}

TEST(AStarCore, SingleGoalCostEqualsDijkstraOnRandomGrids) {
  Rng rng(20260214);
  int reached = 0, unreachable = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const RandomGrid g = MakeGrid(rng, 9, trial % 3 == 0 ? 0.9 : 0.3);
    const Cell s = RandomFreeCell(rng, g), t = RandomFreeCell(rng, g);
    const std::vector<double> d = Dijkstra(g, s);
    for (bool heuristic : {true, false}) {
      GridGraph graph{g, {t}, {0.0}, heuristic};
      const AStarOutcome<Cell> out = AStarSearch(s, graph, AStarCoreOptions{});
      if (std::isinf(d[g.id(t)])) {
        EXPECT_EQ(out.terminal, -1) << trial;
        ++unreachable;
        continue;
      }
      ASSERT_GE(out.terminal, 0) << trial;
      EXPECT_NEAR(out.nodes[out.terminal].g, d[g.id(t)], 1e-9) << trial;
      ExpectValidPath(g, out.path_to(out.terminal), out.nodes[out.terminal].g);
      EXPECT_EQ(out.path_to(out.terminal).front(), s);
      EXPECT_EQ(out.path_to(out.terminal).back(), t);
      ++reached;
    }
  }
  // Both branches were exercised (26-connected site percolation needs about 90 % blocked to cut).
  EXPECT_GT(reached, 20);
  EXPECT_GT(unreachable, 0);
}

TEST(AStarCore, CheapestTerminalIncludingItsCostToFinish) {
  Rng rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const RandomGrid g = MakeGrid(rng, 8, 0.2);
    const Cell s = RandomFreeCell(rng, g);
    GridGraph graph{g, {}, {}, true};
    for (int k = 0; k < 4; ++k) {
      graph.goals.push_back(RandomFreeCell(rng, g));
      graph.finish.push_back(6.0 * rng.uniform());
    }
    const std::vector<double> d = Dijkstra(g, s);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < graph.goals.size(); ++k) best = std::min(best, d[g.id(graph.goals[k])] + graph.finish[k]);
    const AStarOutcome<Cell> out = AStarSearch(s, graph, AStarCoreOptions{});
    if (std::isinf(best)) {
      EXPECT_EQ(out.terminal, -1);
      continue;
    }
    ASSERT_GE(out.terminal, 0);
    double finish = -1.0;
    ASSERT_TRUE(graph.terminal(out.nodes[out.terminal].state, &finish));
    EXPECT_NEAR(out.nodes[out.terminal].g + finish, best, 1e-9) << trial;
  }
}

TEST(AStarCore, BudgetAndAdmitAreRespected) {
  Rng rng(99);
  const RandomGrid g = MakeGrid(rng, 10, 0.3);
  const Cell s = RandomFreeCell(rng, g);
  GridGraph graph{g, {}, {}, false};  // no terminal: the search runs until budget or exhaustion
  AStarCoreOptions o;
  o.max_expansions = 25;
  const AStarOutcome<Cell> out = AStarSearch(s, graph, o);
  EXPECT_EQ(out.terminal, -1);
  EXPECT_EQ(out.expansions, 25);
  // Every state is admitted once, when first reached (the start is not asked).
  EXPECT_EQ(graph.admitted, static_cast<int>(out.nodes.size()) - 1);
  for (const AStarNode<Cell>& n : out.nodes) {
    if (g.blocked[g.id(n.state)]) {
      EXPECT_TRUE(n.closed);
    }
  }
  // Unlimited: exhausts exactly the passable cells reachable from the start.
  GridGraph all{g, {}, {}, false};
  const AStarOutcome<Cell> full = AStarSearch(s, all, AStarCoreOptions{});
  const std::vector<double> d = Dijkstra(g, s);
  int reachable = 0;
  for (double x : d) reachable += std::isfinite(x) ? 1 : 0;
  EXPECT_EQ(full.expansions, reachable);
}

}  // namespace
}  // namespace spot
