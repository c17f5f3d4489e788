// NodeIndex (planner/st_rrt/src/node_index.hpp, a grid over x, y and the scaled time) against brute
// force: nodes added one at a time (the grid growing and re-laid out along the way) and queried
// after insertions; bulk loads queried before (pending nodes) and after rebuild(). The 32-nearest
// lists within a radius must equal the brute-force list, sorted by (squared distance, id) and
// truncated, bit for bit, and the nearest node must be brute force's least (distance, id). Points
// on lattices give many exactly equal distances; lattices whose steps are the cell side or a
// fraction of it put nodes and queries on cell boundaries, with ties across cells; queries lie
// outside the nodes' range, times far from zero, radii beyond the whole extent, caps beyond the
// node count; non-finite and very distant nodes (loose) and a grid coarsened by an outlier.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../src/nearest_set.hpp"
#include "../src/node_index.hpp"

namespace spot {
namespace {

using st_rrt_detail::NearestOne;
using st_rrt_detail::NearestSet;
using st_rrt_detail::NodeIndex;
using Item = NearestSet::Item;

struct Node {
  double x, y, z, t;
};

// Squared distance as nanoflann sums it (x, y, z, then the scaled time).
double Brute2(const double* q, const Node& n, double scale) {
  const double p[4] = {n.x, n.y, n.z, scale * n.t};
  double r = 0.0;
  for (int d = 0; d < 4; ++d) r += (q[d] - p[d]) * (q[d] - p[d]);
  return r;
}

std::vector<Item> BruteNear(const std::vector<Node>& nodes, const double* q, double r2, std::size_t cap,
                            double scale) {
  std::vector<Item> all;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double d2 = Brute2(q, nodes[i], scale);
    if (d2 < r2) all.push_back({static_cast<std::uint32_t>(i), d2});
  }
  std::sort(all.begin(), all.end(), [](const Item& a, const Item& b) {
    return a.second < b.second || (a.second == b.second && a.first < b.first);
  });
  if (all.size() > cap) all.resize(cap);
  return all;
}

void CheckQueries(const NodeIndex& index, const std::vector<Node>& nodes, std::mt19937_64& rng, double scale,
                  bool lattice) {
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::uniform_int_distribution<int> l(0, 10);
  for (int k = 0; k < 3; ++k) {
    const double q[4] = {lattice ? l(rng) * 0.5 : u(rng), lattice ? l(rng) * 0.5 : u(rng),
                         lattice ? l(rng) * 0.25 : 0.3 * u(rng), scale * (lattice ? l(rng) * 0.5 : u(rng))};
    for (double r : {0.5, 1.5, 4.0}) {
      std::vector<Item> got;
      NearestSet rs(r * r, 32, &got);
      index.find(rs, q);
      ASSERT_EQ(got, BruteNear(nodes, q, r * r, 32, scale)) << "n = " << nodes.size() << ", r = " << r;
    }
    NearestOne nn;
    index.find(nn, q);
    ASSERT_EQ(nn.id(), BruteNear(nodes, q, std::numeric_limits<double>::infinity(), 1, scale).at(0).first);
  }
}

// Every list the index gives for q equals brute force's: radii r, caps and the nearest node.
void ExpectBrute(const NodeIndex& index, const std::vector<Node>& nodes, const double* q, double scale,
                 const std::vector<double>& radii, const std::string& what) {
  for (double r : radii) {
    for (std::size_t cap : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{32}, std::size_t{100000}}) {
      std::vector<Item> got;
      NearestSet rs(r * r, cap, &got);
      index.find(rs, q);
      ASSERT_EQ(got, BruteNear(nodes, q, r * r, cap, scale)) << what << ", r = " << r << ", cap = " << cap;
    }
  }
  NearestOne nn;
  index.find(nn, q);
  const std::vector<Item> all = BruteNear(nodes, q, std::numeric_limits<double>::infinity(), 1, scale);
  ASSERT_EQ(nn.size(), all.size()) << what;
  if (!all.empty()) {
    ASSERT_EQ(nn.id(), all[0].first) << what;
  }
}

TEST(NodeIndex, SearchesEqualBruteForceWhileNodesArriveInEveryPart) {
  for (const bool lattice : {false, true}) {
    SCOPED_TRACE(lattice ? "lattice" : "uniform");
    std::mt19937_64 rng(lattice ? 7 : 3);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    std::uniform_int_distribution<int> l(0, 20);
    const double scale = 0.75;
    const double cell = lattice ? 0.5 : 0.7;  // the lattice's step: nodes on cell boundaries
    NodeIndex index;
    index.clear(scale, cell);
    std::vector<Node> nodes;
    for (int i = 0; i < 1500; ++i) {
      const Node n = lattice ? Node{l(rng) * 0.5, l(rng) * 0.5, l(rng) * 0.25, l(rng) * 0.5}
                             : Node{u(rng), u(rng), 0.3 * u(rng), u(rng)};
      nodes.push_back(n);
      index.add(n.x, n.y, n.z, n.t);
      ASSERT_EQ(index.size(), nodes.size());
      ASSERT_EQ(index.pending(), 0u);
      if (i % 7 == 0 || i < 40) CheckQueries(index, nodes, rng, scale, lattice);
    }
    EXPECT_GE(index.layouts(), 4u) << "the grid never grew";
    EXPECT_EQ(index.cell_size(), cell);
    // A bulk load (as after pruning): pending nodes are searched too, then gridded at once.
    index.clear(scale);
    std::vector<Node> half(nodes.begin(), nodes.begin() + 700);
    for (const Node& n : half) index.append(n.x, n.y, n.z, n.t);
    EXPECT_EQ(index.pending(), half.size());
    CheckQueries(index, half, rng, scale, lattice);
    index.rebuild();
    EXPECT_EQ(index.pending(), 0u);
    CheckQueries(index, half, rng, scale, lattice);
    for (std::size_t i = half.size(); i < nodes.size(); ++i) index.append(nodes[i].x, nodes[i].y, nodes[i].z, nodes[i].t);
    CheckQueries(index, nodes, rng, scale, lattice);  // gridded and pending nodes
    index.rebuild();
    CheckQueries(index, nodes, rng, scale, lattice);
  }
}

TEST(NodeIndex, SearchesEqualBruteForceOnUnevenLatticesQueriedFromOutside) {
  std::mt19937_64 rng(5);
  const double steps[] = {0.1, 0.3, 0.7, 1.1, 0.01, 3.3};
  for (int trial = 0; trial < 20000; ++trial) {
    const double st = steps[trial % 6];
    const int k = 2 + trial % 5;
    std::uniform_int_distribution<int> l(0, k), outside(-3 * k, 4 * k);
    const double off = (trial % 7) * 0.37;
    NodeIndex index;
    index.clear(1.0);
    std::vector<Node> nodes;
    const int n = 9 + static_cast<int>(rng() % 120);
    for (int i = 0; i < n; ++i) {
      nodes.push_back({off + l(rng) * st, off + l(rng) * st, off + l(rng) * st, off + l(rng) * st});
      index.append(nodes.back().x, nodes.back().y, nodes.back().z, nodes.back().t);
    }
    index.rebuild();
    for (int j = 0; j < 3; ++j) {
      double q[4];
      for (double& c : q) c = off + outside(rng) * st * ((rng() & 1) ? 1.0 : 0.5);
      for (std::size_t cap : {std::size_t{1}, std::size_t{2}, std::size_t{5}}) {
        std::vector<Item> got;
        NearestSet rs(1e300, cap, &got);
        index.find(rs, q);
        ASSERT_EQ(got, BruteNear(nodes, q, 1e300, cap, 1.0)) << "trial " << trial << ", cap " << cap;
      }
      NearestOne nn;
      index.find(nn, q);
      ASSERT_EQ(nn.id(), BruteNear(nodes, q, 1e300, 1, 1.0).at(0).first) << "trial " << trial;
    }
  }
}

// Lattices whose steps are the cell side, half of it, a third of it (boundaries not representable)
// and steps unrelated to it, offset from the first node (the grid's origin) and from zero; queries on
// the lattice (on boundaries, tied with nodes in several cells), between its points and far outside.
TEST(NodeIndex, SearchesEqualBruteForceOnCellBoundariesAndOutside) {
  const double h = 2.0;
  std::mt19937_64 rng(11);
  int checked = 0;
  for (const double step : {h, h / 2.0, h / 3.0, 0.7, 0.1}) {
    for (const double t0 : {0.0, 0.37, 1.0e5}) {
      for (const double scale : {1.0, 0.75}) {
        SCOPED_TRACE("step " + std::to_string(step) + " t0 " + std::to_string(t0) + " scale " + std::to_string(scale));
        std::uniform_int_distribution<int> l(-4, 4);
        NodeIndex index(scale, h);
        std::vector<Node> nodes;
        // The first node off the lattice's origin, so boundaries fall between and on nodes.
        nodes.push_back({0.5 * step, -0.5 * step, 0.0, t0});
        index.add(nodes.back().x, nodes.back().y, nodes.back().z, nodes.back().t);
        for (int i = 0; i < 300; ++i) {
          nodes.push_back({l(rng) * step, l(rng) * step, l(rng) * 0.5 * step, t0 + l(rng) * step / scale});
          index.add(nodes.back().x, nodes.back().y, nodes.back().z, nodes.back().t);
          if (i % 10 != 9) continue;
          for (int k = 0; k < 4; ++k) {
            std::uniform_int_distribution<int> far(-30, 30);
            const bool outside = k >= 2;
            const double q[4] = {(outside ? far(rng) : l(rng)) * step * (k == 1 ? 0.5 : 1.0),
                                 (outside ? far(rng) : l(rng)) * step, l(rng) * 0.5 * step * (k == 3 ? 9.0 : 1.0),
                                 scale * t0 + (outside ? far(rng) : l(rng)) * step};
            ExpectBrute(index, nodes, q, scale, {step, 2.0 * step, 0.5 * h, h, 3.0 * h, 1e9},
                        "nodes " + std::to_string(nodes.size()) + " query " + std::to_string(k));
            ++checked;
          }
        }
        EXPECT_EQ(index.cell_size(), h);
      }
    }
  }
  EXPECT_EQ(checked, 5 * 3 * 2 * 30 * 4);
}

// Nodes with a non-finite coordinate or more than 1e9 cells away are scanned by every search (loose);
// a node far away but within that coarsens the grid. Non-finite queries find what brute force finds.
TEST(NodeIndex, LooseNodesCoarseGridAndNonFiniteQueries) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  NodeIndex index(0.5, 1.0);
  std::vector<Node> nodes;
  auto add = [&](Node n, bool bulk) {
    nodes.push_back(n);
    if (bulk) {
      index.append(n.x, n.y, n.z, n.t);
    } else {
      index.add(n.x, n.y, n.z, n.t);
    }
  };
  add({nan, 1.0, 1.0, 1.0}, false);  // the first node loose: the grid starts at the next one
  for (int i = 0; i < 200; ++i) add({u(rng), u(rng), u(rng), u(rng)}, false);
  add({1.0, inf, 1.0, 1.0}, false);
  add({1.0, 1.0, 1.0, -inf}, false);
  add({3.0e10, 1.0, 1.0, 1.0}, false);  // 3e10 cells away: loose
  EXPECT_EQ(index.loose(), 4u);
  EXPECT_EQ(index.cell_size(), 1.0);
  for (int k = 0; k < 20; ++k) {
    const double q[4] = {u(rng), u(rng), u(rng), 0.5 * u(rng)};
    ExpectBrute(index, nodes, q, 0.5, {0.5, 2.0, 1e6}, "loose, query " + std::to_string(k));
  }
  add({2.0e5, 2.0e5, 1.0, 4.0e5}, false);  // an outlier: too many cells of side 1
  EXPECT_GT(index.cell_size(), 1.0);
  for (int i = 0; i < 100; ++i) add({u(rng), u(rng), u(rng), u(rng)}, i % 3 == 0);
  index.rebuild();
  for (int k = 0; k < 20; ++k) {
    const double q[4] = {u(rng), u(rng), u(rng), 0.5 * u(rng)};
    ExpectBrute(index, nodes, q, 0.5, {0.5, 2.0, 1e6}, "coarse, query " + std::to_string(k));
  }
  const double q_far[4] = {1.9e5, 2.1e5, 0.0, 2.0e5};
  ExpectBrute(index, nodes, q_far, 0.5, {1e3, 1e6}, "beside the outlier");
  for (const double bad : {nan, inf, -inf}) {
    for (int d = 0; d < 4; ++d) {
      double q[4] = {5.0, 5.0, 5.0, 2.5};
      q[d] = bad;
      ExpectBrute(index, nodes, q, 0.5, {1.0, 1e300}, "non-finite query, coordinate " + std::to_string(d));
    }
  }
}

TEST(NodeIndex, EmptyIndexFindsNothing) {
  NodeIndex index;
  index.clear(1.0);
  std::vector<Item> got;
  NearestSet rs(100.0, 32, &got);
  const double q[4] = {0, 0, 0, 0};
  index.find(rs, q);
  EXPECT_TRUE(got.empty());
  NearestOne nn;
  index.find(nn, q);
  EXPECT_EQ(nn.size(), 0u);
}

}  // namespace
}  // namespace spot
