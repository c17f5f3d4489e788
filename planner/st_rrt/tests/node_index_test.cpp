// NodeIndex (planner/st_rrt/src/node_index.hpp) against brute force: nodes added one at a time
// (the old tree, the recent tree and the scanned tail all holding nodes along the way) and queried
// after every insertion. The 32-nearest lists within a radius must equal the brute-force list,
// sorted by (squared distance, id) and truncated, bit for bit, and the nearest node must be
// brute force's least (distance, id). Points on a lattice give many exactly equal distances; on
// lattices of uneven steps (0.1, 0.3, ...) with queries outside the nodes' box, nanoflann's
// incremental bounds round above true distances, which the result sets' pruning margin covers.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <random>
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

TEST(NodeIndex, SearchesEqualBruteForceWhileNodesArriveInEveryPart) {
  for (const bool lattice : {false, true}) {
    SCOPED_TRACE(lattice ? "lattice" : "uniform");
    std::mt19937_64 rng(lattice ? 7 : 3);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    std::uniform_int_distribution<int> l(0, 20);
    const double scale = 0.75;
    NodeIndex index;
    index.clear(scale);
    std::vector<Node> nodes;
    bool saw_all_parts = false;
    for (int i = 0; i < 1500; ++i) {
      const Node n = lattice ? Node{l(rng) * 0.5, l(rng) * 0.5, l(rng) * 0.25, l(rng) * 0.5}
                             : Node{u(rng), u(rng), 0.3 * u(rng), u(rng)};
      nodes.push_back(n);
      index.add(n.x, n.y, n.z, n.t);
      ASSERT_EQ(index.size(), nodes.size());
      saw_all_parts |= index.in_old_tree() > 0 && index.in_recent_tree() > 0 &&
                       index.in_old_tree() + index.in_recent_tree() < index.size();
      if (i % 7 == 0 || i < 40) CheckQueries(index, nodes, rng, scale, lattice);
    }
    EXPECT_TRUE(saw_all_parts) << "the old tree, the recent tree and the scanned tail never all held nodes";
    // A bulk load (as after pruning) indexes everything in the old tree.
    index.clear(scale);
    for (const Node& n : nodes) index.append(n.x, n.y, n.z, n.t);
    index.rebuild();
    EXPECT_EQ(index.in_old_tree(), nodes.size());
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
