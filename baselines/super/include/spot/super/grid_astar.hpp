// A* on a 3-D grid, 26-connected, Euclidean step costs and the Euclidean heuristic (admissible and
// consistent for this connectivity), as SUPER's front end searches its occupancy map
// (docs/baselines.md "SUPER"). Unknown cells are passable (the exploratory path may enter unknown space); a cell is
// blocked when the caller's predicate says so (SUPER: inflated-occupied or outside the volume).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "spot/super/occupancy_map.hpp"

namespace spot::super {

// Outcome of a grid search.
enum class GridSearchStatus {
  kSuccess,          // reached the goal cell
  kPartial,          // goal unreachable or budget spent; path to the cell closest to the goal
  kStartBlocked,     // no passable cell near the start
  kNoPath,           // nothing better than the start was found
};
// Name of a status.
const char* to_string(GridSearchStatus s);

// Options of GridAStar.
struct GridAStarOptions {
  // Largest number of node expansions [count] (deterministic budget).
  int max_expansions = 200000;
  // When the goal is not reached, return the path to the expanded cell closest to the goal.
  bool allow_partial = true;
  // Search only cells within this Chebyshev distance of the start cell [cells] (0: unlimited).
  int max_radius_cells = 0;
  // Optional box of cells (inclusive corners) outside which `blocked` holds: sizes the array of
  // reached cells of a search with a workspace (any box gives the same result; a cell outside it
  // is only slower).
  std::optional<std::pair<Index3, Index3>> passable_box;
};

// Result of GridAStar.
struct GridSearchResult {
  GridSearchStatus status = GridSearchStatus::kNoPath;
  // Cells from start to the end cell, inclusive.
  std::vector<Index3> cells;
  // Path cost [cells] (sum of step lengths in cell units).
  double cost = 0.0;
  // Expansions used.
  int expansions = 0;
};

// Memory that a series of GridAStar calls may share (their array of reached cells, a few MB that
// would otherwise be allocated and faulted in per call). One caller at a time.
struct GridAStarWorkspace {
  std::vector<int> ids;
};

// Shortest 26-connected path from `start` to `goal` through cells where blocked(c) is false.
// Ties are broken deterministically (lower f, then lower h, then lower insertion order).
// `workspace` (optional) only saves time: with it and a radius or passable box, reached cells are
// indexed in an array instead of a hash map; the result is the same with or without it.
GridSearchResult GridAStar(const Index3& start, const Index3& goal,
                           const std::function<bool(const Index3&)>& blocked,
                           const GridAStarOptions& options = {}, GridAStarWorkspace* workspace = nullptr);

// SUPER's escape search (its Astar::escapePathSearch, astar.cpp): Dijkstra from `start` through
// cells where blocked(c) is false (SUPER: not occupied on the fine map) to the nearest cell by path
// cost where clear(c) holds (SUPER: outside the inflated map), the same 26 moves and step costs as
// GridAStar. kSuccess with the cells from start to that cell inclusive (just {start} when the start
// is clear); kStartBlocked when blocked(start); kNoPath when no clear cell is reached within the
// budget and radius (options.allow_partial is ignored). Ties are broken as in GridAStar.
GridSearchResult EscapeSearch(const Index3& start, const std::function<bool(const Index3&)>& blocked,
                              const std::function<bool(const Index3&)>& clear, const GridAStarOptions& options = {},
                              GridAStarWorkspace* workspace = nullptr);

}  // namespace spot::super
