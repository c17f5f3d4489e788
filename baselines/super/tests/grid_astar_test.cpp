// Grid A* against Dijkstra over the whole grid (the oracle of optimality).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "spot/core/rng.hpp"
#include "spot/super/grid_astar.hpp"

namespace spot::super {
namespace {

struct Grid {
  int nx, ny, nz;
  std::vector<char> blocked;
  bool is_blocked(const Index3& c) const {
    if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= nx || c[1] >= ny || c[2] >= nz) return true;
    return blocked[(c[2] * ny + c[1]) * nx + c[0]] != 0;
  }
};

// Plain Dijkstra over every cell: the exact shortest 26-connected path costs from s, per flat
// cell index (inf where unreachable).
std::vector<double> DijkstraAll(const Grid& g, const Index3& s) {
  const int n = g.nx * g.ny * g.nz;
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  auto id = [&](const Index3& c) { return (c[2] * g.ny + c[1]) * g.nx + c[0]; };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[id(s)] = 0.0;
  q.push({0.0, id(s)});
  while (!q.empty()) {
    auto [d, i] = q.top();
    q.pop();
    if (d > dist[i]) continue;
    const Index3 c = {i % g.nx, (i / g.nx) % g.ny, i / (g.nx * g.ny)};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Index3 m = {c[0] + dx, c[1] + dy, c[2] + dz};
          if ((dx | dy | dz) == 0 || g.is_blocked(m)) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (nd < dist[id(m)]) { dist[id(m)] = nd; q.push({nd, id(m)}); }
        }
  }
  return dist;
}

double Dijkstra(const Grid& g, const Index3& s, const Index3& t) {
  return DijkstraAll(g, s)[(t[2] * g.ny + t[1]) * g.nx + t[0]];
}

TEST(GridAStar, FindsTheDijkstraOptimalCostOnRandomGrids) {
  Rng rng(42);
  int solved = 0;
  for (int trial = 0; trial < 25; ++trial) {
    Grid g{18, 14, 5, {}};
    g.blocked.assign(g.nx * g.ny * g.nz, 0);
    for (auto& b : g.blocked) b = rng.uniform() < 0.3;
    const Index3 s = {0, static_cast<int>(rng.uniform_int(14)), 2};
    const Index3 t = {17, static_cast<int>(rng.uniform_int(14)), static_cast<int>(rng.uniform_int(5))};
    g.blocked[(s[2] * g.ny + s[1]) * g.nx + s[0]] = 0;
    g.blocked[(t[2] * g.ny + t[1]) * g.nx + t[0]] = 0;
    const double oracle = Dijkstra(g, s, t);
    GridAStarOptions opt;
    opt.allow_partial = false;
    const GridSearchResult r = GridAStar(s, t, [&](const Index3& c) { return g.is_blocked(c); }, opt);
    if (std::isinf(oracle)) {
      EXPECT_EQ(r.status, GridSearchStatus::kNoPath);
      continue;
    }
    ++solved;
    ASSERT_EQ(r.status, GridSearchStatus::kSuccess);
    EXPECT_NEAR(r.cost, oracle, 1e-9);
    // The path is a chain of passable 26-neighbours whose lengths add up to the cost.
    double len = 0.0;
    ASSERT_EQ(r.cells.front(), s);
    ASSERT_EQ(r.cells.back(), t);
    for (std::size_t k = 1; k < r.cells.size(); ++k) {
      const Index3& a = r.cells[k - 1];
      const Index3& b = r.cells[k];
      EXPECT_FALSE(g.is_blocked(b));
      const int dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
      ASSERT_LE(std::max({std::abs(dx), std::abs(dy), std::abs(dz)}), 1);
      len += std::sqrt(double(dx * dx + dy * dy + dz * dz));
    }
    EXPECT_NEAR(len, r.cost, 1e-9);
  }
  EXPECT_GT(solved, 10);
}

// SUPER's escape search against the oracle: the cost of its path is the least Dijkstra distance
// over the clear cells, the path is a chain of passable neighbours that meets no clear cell before
// its end, and a dense workspace gives the same cells.
TEST(EscapeSearch, ReachesTheNearestClearCellByDijkstraDistance) {
  Rng rng(7);
  int escaped = 0, unreachable = 0;
  GridAStarWorkspace workspace;
  for (int trial = 0; trial < 40; ++trial) {
    Grid g{16, 12, 6, {}};
    g.blocked.assign(g.nx * g.ny * g.nz, 0);
    std::vector<char> clear(g.blocked.size(), 0);
    const double p_clear = trial % 4 == 3 ? 0.002 : 0.04;
    for (std::size_t i = 0; i < g.blocked.size(); ++i) {
      g.blocked[i] = rng.uniform() < 0.3;
      clear[i] = !g.blocked[i] && rng.uniform() < p_clear;
    }
    const Index3 s = {static_cast<int>(rng.uniform_int(16)), static_cast<int>(rng.uniform_int(12)), 3};
    auto flat = [&](const Index3& c) { return (c[2] * g.ny + c[1]) * g.nx + c[0]; };
    g.blocked[flat(s)] = 0;
    clear[flat(s)] = 0;
    auto blocked = [&](const Index3& c) { return g.is_blocked(c); };
    auto is_clear = [&](const Index3& c) { return !g.is_blocked(c) && clear[flat(c)] != 0; };
    const std::vector<double> dist = DijkstraAll(g, s);
    double oracle = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < dist.size(); ++i)
      if (clear[i]) oracle = std::min(oracle, dist[i]);
    GridAStarOptions opt;
    opt.max_radius_cells = 20;  // larger than the grid: no cell is cut off
    const GridSearchResult r = EscapeSearch(s, blocked, is_clear, opt);
    const GridSearchResult dense = EscapeSearch(s, blocked, is_clear, opt, &workspace);
    EXPECT_EQ(dense.status, r.status);
    EXPECT_EQ(dense.cells, r.cells);
    if (std::isinf(oracle)) {
      ++unreachable;
      EXPECT_EQ(r.status, GridSearchStatus::kNoPath);
      continue;
    }
    ++escaped;
    ASSERT_EQ(r.status, GridSearchStatus::kSuccess);
    EXPECT_NEAR(r.cost, oracle, 1e-9);
    ASSERT_EQ(r.cells.front(), s);
    EXPECT_TRUE(is_clear(r.cells.back()));
    double len = 0.0;
    for (std::size_t k = 1; k < r.cells.size(); ++k) {
      const Index3& a = r.cells[k - 1];
      const Index3& b = r.cells[k];
      EXPECT_FALSE(g.is_blocked(b));
      if (k + 1 < r.cells.size()) {
        EXPECT_FALSE(is_clear(b));
      }
      const int dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
      ASSERT_LE(std::max({std::abs(dx), std::abs(dy), std::abs(dz)}), 1);
      len += std::sqrt(double(dx * dx + dy * dy + dz * dz));
    }
    EXPECT_NEAR(len, r.cost, 1e-9);
  }
  EXPECT_GT(escaped, 20);
  EXPECT_GT(unreachable, 0);
}

TEST(EscapeSearch, AClearStartIsItsOwnEscapeAndABlockedStartHasNone) {
  Grid g{6, 6, 3, {}};
  g.blocked.assign(g.nx * g.ny * g.nz, 0);
  auto blocked = [&](const Index3& c) { return g.is_blocked(c); };
  const Index3 s = {2, 2, 1};
  const GridSearchResult own = EscapeSearch(s, blocked, [&](const Index3& c) { return c == s; });
  ASSERT_EQ(own.status, GridSearchStatus::kSuccess);
  EXPECT_EQ(own.cells, std::vector<Index3>{s});
  EXPECT_EQ(own.cost, 0.0);
  g.blocked[(1 * 6 + 2) * 6 + 2] = 1;
  EXPECT_EQ(EscapeSearch(s, blocked, [](const Index3&) { return true; }).status, GridSearchStatus::kStartBlocked);
}

TEST(GridAStar, PartialPathEndsAtTheReachableCellClosestToTheGoal) {
  // A wall at x = 6 seals the goal off; the closest reachable cells are at x = 5.
  Grid g{12, 8, 3, {}};
  g.blocked.assign(g.nx * g.ny * g.nz, 0);
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 8; ++y) g.blocked[(z * 8 + y) * 12 + 6] = 1;
  const GridSearchResult r = GridAStar({0, 2, 1}, {11, 2, 1}, [&](const Index3& c) { return g.is_blocked(c); });
  ASSERT_EQ(r.status, GridSearchStatus::kPartial);
  EXPECT_EQ(r.cells.back(), (Index3{5, 2, 1}));
}

TEST(GridAStar, DenseIndexAndWorkspaceGiveTheHashIndexResult) {
  // The passable box sizes the reached-cell array only (a box too small sends cells to the hash
  // map); a shared workspace is left clean for the next search. Same cells, cost and expansions.
  Rng rng(7);
  GridAStarWorkspace workspace;
  for (int trial = 0; trial < 20; ++trial) {
    Grid g{20, 16, 6, {}};
    g.blocked.assign(g.nx * g.ny * g.nz, 0);
    for (auto& b : g.blocked) b = rng.uniform() < 0.25;
    const Index3 s = {1, static_cast<int>(rng.uniform_int(16)), 2};
    const Index3 t = {18, static_cast<int>(rng.uniform_int(16)), static_cast<int>(rng.uniform_int(6))};
    g.blocked[(s[2] * g.ny + s[1]) * g.nx + s[0]] = 0;
    auto blocked = [&](const Index3& c) { return g.is_blocked(c); };
    const GridSearchResult plain = GridAStar(s, t, blocked);
    GridAStarOptions boxed;
    boxed.passable_box = std::make_pair(Index3{0, 0, 0}, trial % 2 ? Index3{19, 15, 5} : Index3{9, 15, 3});
    for (GridAStarWorkspace* ws : {static_cast<GridAStarWorkspace*>(nullptr), &workspace}) {
      const GridSearchResult r = GridAStar(s, t, blocked, boxed, ws);
      EXPECT_EQ(r.status, plain.status);
      EXPECT_EQ(r.cells, plain.cells);
      EXPECT_EQ(r.cost, plain.cost);
      EXPECT_EQ(r.expansions, plain.expansions);
    }
  }
  EXPECT_TRUE(std::all_of(workspace.ids.begin(), workspace.ids.end(), [](int id) { return id == -1; }));
}

TEST(GridAStar, AWorkspaceOfAGrowingBoxIsResizedRarelyAndGivesTheHashIndexResult) {
  // The passable box follows the vehicle and grows a slice at a time (SUPER's replans): the
  // workspace array must not be reallocated per search (it was: 71 fills in one super-1 trial),
  // and the searches must stay those of the hash index.
  Rng rng(11);
  Grid g{60, 16, 6, {}};
  g.blocked.assign(g.nx * g.ny * g.nz, 0);
  for (auto& b : g.blocked) b = rng.uniform() < 0.2;
  auto blocked = [&](const Index3& c) { return g.is_blocked(c); };
  GridAStarWorkspace workspace;
  int resizes = 0;
  std::size_t last_size = 0;
  for (int x_hi = 4; x_hi < 60; ++x_hi) {
    const Index3 s = {0, 8, 3};
    const Index3 t = {x_hi, static_cast<int>(rng.uniform_int(16)), static_cast<int>(rng.uniform_int(6))};
    g.blocked[(s[2] * g.ny + s[1]) * g.nx + s[0]] = 0;
    GridAStarOptions boxed;
    boxed.passable_box = std::make_pair(Index3{0, 0, 0}, Index3{x_hi, 15, 5});
    const GridSearchResult plain = GridAStar(s, t, blocked);
    const GridSearchResult r = GridAStar(s, t, blocked, boxed, &workspace);
    EXPECT_EQ(r.status, plain.status);
    EXPECT_EQ(r.cells, plain.cells);
    EXPECT_EQ(r.cost, plain.cost);
    if (workspace.ids.size() != last_size) ++resizes;
    last_size = workspace.ids.size();
  }
  // 56 boxes from 6 to 61 slices: growth by half again needs at most log_1.5(61 / 6) + 1 = 7.
  EXPECT_LE(resizes, 7);
  EXPECT_TRUE(std::all_of(workspace.ids.begin(), workspace.ids.end(), [](int id) { return id == -1; }));
}

}  // namespace
}  // namespace spot::super
