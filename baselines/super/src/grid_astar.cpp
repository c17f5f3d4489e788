// Grid A*. Nodes live in a vector indexed through a hash map of packed cell keys, so the search
// touches only the cells it reaches (the map is large, a search is local). The heuristic is the
// Euclidean distance in cells: each 26-connected step costs its own Euclidean length, so the
// heuristic never overestimates and is consistent; the first time the goal is popped its cost is
// optimal (tested against Dijkstra over the whole grid).
#include "spot/super/grid_astar.hpp"

#include <cmath>
#include <queue>
#include <unordered_map>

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

struct Node {
  Index3 cell;
  double g;
  int parent;
  bool closed;
};

struct Entry {
  double f, h;
  std::int64_t seq;
  int node;
  bool operator>(const Entry& o) const {
    if (f != o.f) return f > o.f;
    if (h != o.h) return h > o.h;
    return seq > o.seq;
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
  std::vector<Node> nodes;
  std::unordered_map<std::int64_t, int> index;
  index.reserve(4096);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::int64_t seq = 0;
  nodes.push_back({start, 0.0, -1, false});
  index.emplace(Pack(start), 0);
  open.push({Dist(start, goal), Dist(start, goal), seq++, 0});
  int best = 0;
  double best_h = Dist(start, goal);
  int goal_node = -1;
  while (!open.empty()) {
    const Entry e = open.top();
    open.pop();
    Node& n = nodes[e.node];
    if (n.closed) continue;
    n.closed = true;
    if (e.h < best_h) { best_h = e.h; best = e.node; }
    if (n.cell == goal) { goal_node = e.node; break; }
    if (result.expansions >= options.max_expansions) break;
    ++result.expansions;
    const Index3 c = n.cell;
    const double g = n.g;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index3 m = {c[0] + dx, c[1] + dy, c[2] + dz};
          if (options.max_radius_cells > 0 &&
              (std::abs(m[0] - start[0]) > options.max_radius_cells ||
               std::abs(m[1] - start[1]) > options.max_radius_cells ||
               std::abs(m[2] - start[2]) > options.max_radius_cells))
            continue;
          const double ng = g + std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
          auto [it, inserted] = index.emplace(Pack(m), static_cast<int>(nodes.size()));
          if (inserted) {
            if (blocked(m)) {
              nodes.push_back({m, 0.0, -1, true});  // remembered as closed: never expanded
              continue;
            }
            nodes.push_back({m, ng, e.node, false});
          } else {
            Node& o = nodes[it->second];
            if (o.closed || ng >= o.g) continue;
            o.g = ng;
            o.parent = e.node;
          }
          const double h = Dist(m, goal);
          open.push({ng + h, h, seq++, it->second});
        }
  }
  int end = goal_node;
  if (end < 0) {
    if (!options.allow_partial || best == 0) {
      result.status = GridSearchStatus::kNoPath;
      return result;
    }
    end = best;
    result.status = GridSearchStatus::kPartial;
  } else {
    result.status = GridSearchStatus::kSuccess;
  }
  result.cost = nodes[end].g;
  for (int i = end; i >= 0; i = nodes[i].parent) result.cells.push_back(nodes[i].cell);
  std::reverse(result.cells.begin(), result.cells.end());
  return result;
}

}  // namespace spot::super
