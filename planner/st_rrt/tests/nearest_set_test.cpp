// NearestSet (planner/st_rrt/src/nearest_set.hpp) against its oracle: every point below the radius,
// sorted by (squared distance, id), truncated to the cap. Fed by nanoflann's dynamic index, as the
// tree feeds it, on clouds with many exactly equal distances (points on a lattice) so the tie rule
// is exercised.
#include <gtest/gtest.h>

// nanoflann 1.4 trips -Wmaybe-uninitialized on its own root_bbox copy (as in st_rrt_star.cpp).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "../src/nearest_set.hpp"

namespace spot {
namespace {

struct Cloud {
  std::vector<std::array<double, 4>> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const { return false; }
};
using Tree = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 4,
                                                        std::uint32_t>;

using Item = st_rrt_detail::NearestSet::Item;

std::vector<Item> Oracle(const Cloud& c, const double q[4], double r2, std::size_t cap) {
  std::vector<Item> all;
  for (std::size_t i = 0; i < c.pts.size(); ++i) {
    double d2 = 0.0;
    for (int d = 0; d < 4; ++d) {
      const double diff = q[d] - c.pts[i][static_cast<std::size_t>(d)];
      d2 += diff * diff;
    }
    if (d2 < r2) all.push_back({static_cast<std::uint32_t>(i), d2});
  }
  std::sort(all.begin(), all.end(), [](const Item& a, const Item& b) {
    return a.second < b.second || (a.second == b.second && a.first < b.first);
  });
  if (all.size() > cap) all.resize(cap);
  return all;
}

TEST(NearestSet, EqualsSortedTruncatedRadiusSearchWithTies) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> lattice(0, 6);
  std::uniform_real_distribution<double> real(0.0, 6.0);
  for (int round = 0; round < 20; ++round) {
    Cloud c;
    Tree tree(4, c, nanoflann::KDTreeSingleIndexAdaptorParams(4), std::size_t{1} << 16);
    const bool on_lattice = round % 2 == 0;  // lattice points: many equal distances
    for (int i = 0; i < 600; ++i) {
      std::array<double, 4> p;
      for (double& x : p) x = on_lattice ? lattice(rng) : real(rng);
      c.pts.push_back(p);
      tree.addPoints(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i));
      if (i % 37 != 0) continue;
      for (std::size_t cap : {std::size_t{0}, std::size_t{1}, std::size_t{5}, std::size_t{32}, std::size_t{10000}}) {
        double q[4];
        for (double& x : q) x = on_lattice ? lattice(rng) : real(rng);
        const double r2 = on_lattice ? 4.0 : real(rng) * real(rng);
        std::vector<Item> got;
        st_rrt_detail::NearestSet rs(r2, cap, &got);
        tree.findNeighbors(rs, q, nanoflann::SearchParams());
        ASSERT_EQ(got, Oracle(c, q, r2, cap)) << "round " << round << " points " << i + 1 << " cap " << cap;
      }
    }
  }
}

// The set's list does not depend on the order the points are offered in (the grid's order differs
// from the kd-tree's): every point of a lattice cloud (ties everywhere) offered in shuffled orders.
TEST(NearestSet, EqualsSortedTruncatedWhateverTheOfferOrder) {
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int> lattice(0, 4);
  for (int round = 0; round < 200; ++round) {
    Cloud c;
    const int n = 1 + round % 97;
    for (int i = 0; i < n; ++i) {
      std::array<double, 4> p;
      for (double& x : p) x = lattice(rng);
      c.pts.push_back(p);
    }
    double q[4];
    for (double& x : q) x = lattice(rng);
    std::vector<std::uint32_t> order(c.pts.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    for (std::size_t cap : {std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{32}, std::size_t{1000}}) {
      for (const double r2 : {3.0, 1e9}) {
        std::shuffle(order.begin(), order.end(), rng);
        std::vector<Item> got;
        st_rrt_detail::NearestSet rs(r2, cap, &got);
        for (std::uint32_t i : order) {
          double d2 = 0.0;
          for (int d = 0; d < 4; ++d) {
            const double diff = q[d] - c.pts[i][static_cast<std::size_t>(d)];
            d2 += diff * diff;
          }
          rs.addPoint(d2, i);
        }
        ASSERT_EQ(got, Oracle(c, q, r2, cap)) << "round " << round << " cap " << cap;
      }
    }
  }
}

}  // namespace
}  // namespace spot
