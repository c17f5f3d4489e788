// NodeIndex (planner/st_rrt/src/node_index.hpp) against brute force: nodes added one at a time
// (the old tree, the recent tree and the scanned tail all holding nodes along the way) and queried
// after every insertion. The 32-nearest lists within a radius must equal the brute-force list,
// sorted by (squared distance, id) and truncated, bit for bit; the nearest node must be at the
// brute-force minimum distance. Points on a lattice give many exactly equal distances.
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
    std::uint32_t idx = 0;
    double d2 = 0.0;
    nanoflann::KNNResultSet<double, std::uint32_t> nn(1);
    nn.init(&idx, &d2);
    index.find(nn, q);
    double best = std::numeric_limits<double>::infinity();
    for (const Node& n : nodes) best = std::min(best, Brute2(q, n, scale));
    ASSERT_EQ(nn.size(), 1u);
    ASSERT_EQ(d2, best);
    ASSERT_EQ(Brute2(q, nodes[idx], scale), best);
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

TEST(NodeIndex, EmptyIndexFindsNothing) {
  NodeIndex index;
  index.clear(1.0);
  std::vector<Item> got;
  NearestSet rs(100.0, 32, &got);
  const double q[4] = {0, 0, 0, 0};
  index.find(rs, q);
  EXPECT_TRUE(got.empty());
  std::uint32_t idx = 0;
  double d2 = 0.0;
  nanoflann::KNNResultSet<double, std::uint32_t> nn(1);
  nn.init(&idx, &d2);
  index.find(nn, q);
  EXPECT_EQ(nn.size(), 0u);
}

}  // namespace
}  // namespace spot
