// Grid A* on the shared search core (spot/core/astar.hpp): the states are cells (indexed in an
// array over the reachable box, by packed 64-bit keys outside it), so the search touches only the
// cells it reaches (the map is large, a search is local). The heuristic is the Euclidean distance
// in cells: each 26-connected step costs its own Euclidean length, so the heuristic never
// overestimates and is consistent; the first time the goal is popped its cost is optimal (tested
// against Dijkstra over the whole grid). Blocked cells are asked once, when first reached (the
// core's admit).
// Why a dense index: a hash-map insertion per reached cell (an allocation each, found or not) was
// most of a search. With a radius or a passable box the reached cells lie in a known box, so
// with a caller's workspace their nodes are looked up in an array over it (cells outside it, if
// the box is too small, go to a hash map: the box only sizes the array, it never changes the
// search).
#include "spot/super/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "spot/core/astar.hpp"

namespace spot::super {
namespace {

constexpr std::int64_t kPackOffset = 1 << 20;

std::int64_t Pack(const Index3& c) {
  return ((c[0] + kPackOffset) << 42) | ((c[1] + kPackOffset) << 21) | (c[2] + kPackOffset);
}

// The core's state index as an array of node ids over the box [lo, hi] of cells (inclusive), a
// hash map for the cells outside it. The array is `storage` (grown as needed; -1 everywhere
// outside a search, so only the reached slots are reset afterwards, not the whole box).
class DenseCellIndex {
 public:
  DenseCellIndex(const Index3& lo, const Index3& hi, std::vector<int>* storage) : lo_(lo), ids_(*storage) {
    for (int k = 0; k < 3; ++k) size_[k] = std::max(0, hi[k] - lo[k] + 1);
    const std::size_t n = static_cast<std::size_t>(size_[0]) * size_[1] * size_[2];
    // The box moves with the vehicle and grows by a slice at a time: grow the array by half again
    // (every new slot -1), not to the exact size, or every search reallocates and fills it.
    if (ids_.size() < n) ids_.resize(std::max(n, ids_.size() + ids_.size() / 2), -1);
  }
  template <typename Graph>
  std::pair<int, bool> emplace(const Graph& graph, const Index3& c, int id) {
    int* slot = find(c);
    if (!slot) {
      auto [it, inserted] = outside_.emplace(graph.key(c), id);
      return {it->second, inserted};
    }
    if (*slot >= 0) return {*slot, false};
    *slot = id;
    return {id, true};
  }
  // Back to all -1: the slots of the reached states.
  void reset(const std::vector<AStarNode<Index3>>& nodes) {
    for (const AStarNode<Index3>& n : nodes)
      if (int* slot = find(n.state)) *slot = -1;
  }

 private:
  int* find(const Index3& c) {
    // One unsigned comparison per axis tests 0 <= x < size (a negative x wraps above any size).
    const unsigned x = static_cast<unsigned>(c[0] - lo_[0]), y = static_cast<unsigned>(c[1] - lo_[1]),
                   z = static_cast<unsigned>(c[2] - lo_[2]);
    if (x >= static_cast<unsigned>(size_[0]) || y >= static_cast<unsigned>(size_[1]) ||
        z >= static_cast<unsigned>(size_[2]))
      return nullptr;
    return &ids_[(static_cast<std::size_t>(z) * size_[1] + y) * size_[0] + x];
  }

  Index3 lo_;
  Index3 size_ = {0, 0, 0};
  std::vector<int>& ids_;
  std::unordered_map<std::uint64_t, int> outside_;
};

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
    // A cell strictly inside the radius box has all its neighbours within it: no test per move.
    const int r = max_radius_cells;
    const bool interior = r <= 0 || (std::abs(c[0] - start[0]) < r && std::abs(c[1] - start[1]) < r &&
                                     std::abs(c[2] - start[2]) < r);
    for (const Move& mv : kMoves.moves) {
      const Index3 m = {c[0] + mv.d[0], c[1] + mv.d[1], c[2] + mv.d[2]};
      if (!interior && (std::abs(m[0] - start[0]) > r || std::abs(m[1] - start[1]) > r ||
                        std::abs(m[2] - start[2]) > r))
        continue;
      emit(m, g + mv.step);
    }
  }

 private:
  // The 26 moves in the order of the loops dz, dy, dx over -1..1 (the emission order decides the
  // insertion order, so ties), each with its step length sqrt(1), sqrt(2) or sqrt(3) (the same
  // correctly rounded values as computed per step). A table instead of the loops with their skip
  // of (0, 0, 0): 10.3 M moves in BM_Replay/super_5.
  struct Move {
    int d[3];
    double step;
  };
  struct Moves {
    Move moves[26];
    Moves() {
      const double len[4] = {0.0, 1.0, std::sqrt(2.0), std::sqrt(3.0)};
      int k = 0;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if (dx == 0 && dy == 0 && dz == 0) continue;
            moves[k++] = Move{{dx, dy, dz}, len[dx * dx + dy * dy + dz * dz]};
          }
    }
  };
  static const Moves kMoves;
};
const Grid::Moves Grid::kMoves;

// The escape search's graph: Grid's cells and moves, no heuristic (Dijkstra), and every clear
// cell a terminal (the core pops terminals by cost, so the nearest clear cell wins).
struct EscapeGrid : Grid {
  const std::function<bool(const Index3&)>& clear;
  EscapeGrid(const Index3& s, const std::function<bool(const Index3&)>& b, const std::function<bool(const Index3&)>& c,
             int radius)
      : Grid{s, s, b, radius}, clear(c) {}
  double heuristic(const Index3&) const { return 0.0; }
  bool terminal(const Index3& c, double* cost) const {
    *cost = 0.0;
    return clear(c);
  }
};

// The core search with a dense index when the reachable cells are bounded (a radius or a box).
template <typename Graph>
AStarOutcome<Index3> Search(const Index3& start, Graph& grid, const AStarCoreOptions& core,
                            const GridAStarOptions& options, GridAStarWorkspace* workspace) {
  // Without a workspace the array would be allocated and cleared per call (a few MB for a search
  // that may expand a handful of cells): the hash map then.
  const int r = options.max_radius_cells;
  if (!workspace || (r <= 0 && !options.passable_box)) return AStarSearch(start, grid, core);
  // Reached cells are passable cells or their blocked neighbours: one cell around the box.
  Index3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    lo[k] = r > 0 ? start[k] - r : std::numeric_limits<int>::min();
    hi[k] = r > 0 ? start[k] + r : std::numeric_limits<int>::max();
    if (options.passable_box) {
      lo[k] = std::max(lo[k], std::min(start[k], options.passable_box->first[k]) - 1);
      hi[k] = std::min(hi[k], std::max(start[k], options.passable_box->second[k]) + 1);
    }
  }
  double volume = 1.0;
  for (int k = 0; k < 3; ++k) volume *= std::max(0.0, static_cast<double>(hi[k]) - lo[k] + 1.0);
  // An unbounded or huge box (an array of more than 2^23 ids, 32 MB) stays with the hash map.
  if (volume > double(1 << 23)) return AStarSearch(start, grid, core);
  DenseCellIndex index(lo, hi, &workspace->ids);
  AStarOutcome<Index3> out = AStarSearch(start, grid, core, index);
  index.reset(out.nodes);
  return out;
}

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
                           const GridAStarOptions& options, GridAStarWorkspace* workspace) {
  GridSearchResult result;
  if (blocked(start)) {
    result.status = GridSearchStatus::kStartBlocked;
    return result;
  }
  Grid grid{start, goal, blocked, options.max_radius_cells};
  AStarCoreOptions core;
  core.max_expansions = options.max_expansions;
  core.reserve_states = 4096;
  const AStarOutcome<Index3> search = Search(start, grid, core, options, workspace);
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

GridSearchResult EscapeSearch(const Index3& start, const std::function<bool(const Index3&)>& blocked,
                              const std::function<bool(const Index3&)>& clear, const GridAStarOptions& options,
                              GridAStarWorkspace* workspace) {
  GridSearchResult result;
  if (blocked(start)) {
    result.status = GridSearchStatus::kStartBlocked;
    return result;
  }
  EscapeGrid grid(start, blocked, clear, options.max_radius_cells);
  AStarCoreOptions core;
  core.max_expansions = options.max_expansions;
  core.reserve_states = 256;
  const AStarOutcome<Index3> search = Search(start, grid, core, options, workspace);
  result.expansions = search.expansions;
  if (search.terminal < 0) {
    result.status = GridSearchStatus::kNoPath;
    return result;
  }
  result.status = GridSearchStatus::kSuccess;
  result.cost = search.nodes[search.terminal].g;
  result.cells = search.path_to(search.terminal);
  return result;
}

}  // namespace spot::super
