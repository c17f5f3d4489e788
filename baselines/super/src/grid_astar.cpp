// Grid A* on the shared search core (spot/core/astar.hpp): the states are cells, packed into 64-bit
// keys, so the search touches only the cells it reaches (the map is large, a search is local). The
// heuristic is the Euclidean distance in cells: each 26-connected step costs its own Euclidean
// length, so the heuristic never overestimates and is consistent; the first time the goal is
// popped its cost is optimal (tested against Dijkstra over the whole grid). Blocked cells are
// asked once, when first reached (the core's admit).
#include "spot/super/grid_astar.hpp"

#include <cmath>

#include "spot/core/astar.hpp"

namespace spot::super {
namespace {

std::int64_t Pack(const Index3& c) {
  constexpr std::int64_t kOff = 1 << 20;
  return ((c[0] + kOff) << 42) | ((c[1] + kOff) << 21) | (c[2] + kOff);
}

double Dist(const Index3& a, const Index3& b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The 26-connected grid within max_radius_cells of the start (the core's Graph).
struct Grid {
  using State = Index3;
  const Index3& start;
  const Index3& goal;
  const std::function<bool(const Index3&)>& blocked;
  int max_radius_cells;

  std::uint64_t key(const Index3& c) const { return static_cast<std::uint64_t>(Pack(c)); }
  double heuristic(const Index3& c) const { return Dist(c, goal); }
  bool terminal(const Index3& c, double* cost) const {
    *cost = 0.0;
    return c == goal;
  }
  bool admit(const Index3& c) const { return !blocked(c); }
  template <typename Emit>
  void expand(const Index3& c, double g, Emit&& emit) const {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index3 m = {c[0] + dx, c[1] + dy, c[2] + dz};
          if (max_radius_cells > 0 &&
              (std::abs(m[0] - start[0]) > max_radius_cells || std::abs(m[1] - start[1]) > max_radius_cells ||
               std::abs(m[2] - start[2]) > max_radius_cells))
            continue;
          emit(m, g + std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz)));
        }
  }
};

}  // namespace

const char* to_string(GridSearchStatus s) {
  switch (s) {
    case GridSearchStatus::kSuccess: return "success";
    case GridSearchStatus::kPartial: return "partial";
    case GridSearchStatus::kStartBlocked: return "start_blocked";
    case GridSearchStatus::kNoPath: return "no_path";
  }
  return "?";
}

GridSearchResult GridAStar(const Index3& start, const Index3& goal,
                           const std::function<bool(const Index3&)>& blocked,
                           const GridAStarOptions& options) {
  GridSearchResult result;
  if (blocked(start)) {
    result.status = GridSearchStatus::kStartBlocked;
    return result;
  }
  Grid grid{start, goal, blocked, options.max_radius_cells};
  AStarCoreOptions core;
  core.max_expansions = options.max_expansions;
  core.reserve_states = 4096;
  const AStarOutcome<Index3> search = AStarSearch(start, grid, core);
  result.expansions = search.expansions;
  int end = search.terminal;
  if (end < 0) {
    if (!options.allow_partial || search.best == 0) {
      result.status = GridSearchStatus::kNoPath;
      return result;
    }
    end = search.best;
    result.status = GridSearchStatus::kPartial;
  } else {
    result.status = GridSearchStatus::kSuccess;
  }
  result.cost = search.nodes[end].g;
  result.cells = search.path_to(end);
  return result;
}

}  // namespace spot::super
