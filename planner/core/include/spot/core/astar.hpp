// One best-first (A*) search core for every graph search of the project: SUPER's 26-connected grid
// A* (baselines/super/grid_astar.cpp) and SOGM's kinodynamic space-time A*
// (baselines/sogm/st_astar.cpp) are this template with their own states, neighbours, heuristic and
// terminal test. Header-only: the callables are inlined into each search.
//
// The search:
// * States are interned through a state index, by default a hash map of 64-bit keys (the graphs
//   are far too large to allocate: only the reached states are stored); nodes live in a vector,
//   the open list is a binary heap of (f, h, insertion order) with deterministic ties (lower f,
//   then lower h, then the earlier insertion).
// * A popped state that is a terminal (`Graph::terminal`, with its cost to finish) pushes a virtual
//   goal entry with f = g + that cost; the search ends when the virtual goal is popped, so the
//   cheapest terminal including its cost to finish wins. A goal test with cost 0 behaves exactly as
//   "stop when the goal is popped" (nothing can be popped between the goal and its virtual entry:
//   every other entry has f > g or is a closed copy of the goal).
// * `Graph::admit` is asked once per state, when it is first reached; a state it refuses is
//   remembered as closed and never asked again (SUPER's blocked cells).
// * Budget: the search stops before the expansion that would exceed `max_expansions`; terminals do
//   not count as expansions.
// With a consistent heuristic the first terminal popped is optimal (tested against Dijkstra in
// planner/core/tests/astar_test.cpp).
//
// The Graph concept (all members callable on a const or non-const Graph):
//   using State = ...;                                              // copyable
//   std::uint64_t key(const State&)                                 // injective on reached states
//                                                                   // or compared whole by the index
//   double heuristic(const State&)                                  // of the state alone: computed
//                                                                   // once, at its first reach
//   bool terminal(const State&, double* cost_to_finish)             // true: a terminal
//   bool admit(const State&)                                        // first reach: false = blocked
//   void expand(const State& s, double g, Emit&& emit)              // emit(next, g_next) per move
// (expand computes the successor's cost g_next from g itself, so each search keeps its own order
// of floating-point additions.)
//
// The state index maps a state to its node; the default is a hash map of the graph's keys
// (HashStateIndex). A search over a bounded grid passes a dense one (SUPER's DenseCellIndex, which
// reads the cell itself and needs a key only outside its box): the index only looks nodes up, so
// which one is used changes nothing but the speed.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

namespace spot {

// One stored state of the search.
template <typename State>
struct AStarNode {
  State state;
  double g = 0.0;    // cost from the start
  int parent = -1;   // index of the predecessor, -1 at the start
  bool closed = false;
  double h = 0.0;    // the heuristic, computed once at the first reach (a state's h never changes)
};

// What the search found.
template <typename State>
struct AStarOutcome {
  // Every reached state (index 0 is the start).
  std::vector<AStarNode<State>> nodes;
  // Node of the terminal that closed the search, -1 when none did (budget or graph exhausted).
  int terminal = -1;
  // The expanded node with the smallest heuristic (the start when nothing beat it) and that h.
  int best = 0;
  double best_h = 0.0;
  // Expansions used.
  int expansions = 0;

  // States from the start to node `end`, inclusive.
  std::vector<State> path_to(int end) const {
    std::vector<State> out;
    for (int i = end; i >= 0; i = nodes[i].parent) out.push_back(nodes[i].state);
    std::reverse(out.begin(), out.end());
    return out;
  }
};

// Options of the core.
struct AStarCoreOptions {
  // Largest number of expansions [count] (deterministic budget).
  int max_expansions = 200000;
  // Buckets reserved in the state index up front.
  std::size_t reserve_states = 4096;
};

// The default state index: a hash map from the graph's keys to node ids.
class HashStateIndex {
 public:
  explicit HashStateIndex(std::size_t reserve_states) { map_.reserve(reserve_states); }
  // The node of state s and false, or (first reach) `id`, now stored for s, and true.
  template <typename Graph, typename State>
  std::pair<int, bool> emplace(const Graph& graph, const State& s, int id) {
    auto [it, inserted] = map_.emplace(graph.key(s), id);
    return {it->second, inserted};
  }

 private:
  std::unordered_map<std::uint64_t, int> map_;
};

// Best-first search from `start` over `graph` (see the file comment), states indexed by `index`
// (an object with HashStateIndex's emplace, empty when the search starts).
template <typename Graph, typename StateIndex>
AStarOutcome<typename Graph::State> AStarSearch(const typename Graph::State& start, Graph& graph,
                                                const AStarCoreOptions& options, StateIndex& index) {
  using State = typename Graph::State;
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
  AStarOutcome<State> out;
  std::vector<AStarNode<State>>& nodes = out.nodes;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::int64_t seq = 0;
  const double h0 = graph.heuristic(start);
  nodes.push_back({start, 0.0, -1, false, h0});
  index.emplace(graph, start, 0);
  open.push({h0, h0, seq++, 0, -1});
  out.best_h = h0;
  int node_count = 1;  // nodes.size()
  while (!open.empty()) {
    const Entry e = open.top();
    open.pop();
    if (e.node < 0) {
      out.terminal = e.via;
      break;
    }
    if (nodes[e.node].closed) continue;
    nodes[e.node].closed = true;
    const State s = nodes[e.node].state;
    const double g = nodes[e.node].g;
    if (e.h < out.best_h) {
      out.best_h = e.h;
      out.best = e.node;
    }
    double finish = 0.0;
    if (graph.terminal(s, &finish)) {
      open.push({g + finish, 0.0, seq++, -1, e.node});
      continue;
    }
    if (out.expansions >= options.max_expansions) break;
    ++out.expansions;
    const int from = e.node;
    graph.expand(s, g, [&](const State& next, double ng) {
      // The id a first reach gets, nodes.size() (kept as a count: computing it per move, a
      // division by the node size, was 4 % of SUPER's grid search).
      const std::pair<int, bool> slot = index.emplace(graph, next, node_count);
      const int id = slot.first;
      if (slot.second) {
        ++node_count;
        if (!graph.admit(next)) {
          nodes.push_back({next, 0.0, -1, true});  // remembered as closed: never expanded
          return;
        }
        nodes.push_back({next, ng, from, false, graph.heuristic(next)});
      } else {
        AStarNode<State>& n = nodes[id];
        if (n.closed || ng >= n.g) return;
        n.g = ng;
        n.parent = from;
      }
      const double h = nodes[id].h;
      open.push({ng + h, h, seq++, id, -1});
    });
  }
  return out;
}

// The search with the default hash-map index (options.reserve_states buckets).
template <typename Graph>
AStarOutcome<typename Graph::State> AStarSearch(const typename Graph::State& start, Graph& graph,
                                                const AStarCoreOptions& options) {
  HashStateIndex index(options.reserve_states);
  return AStarSearch(start, graph, options, index);
}

}  // namespace spot
