// Nearest-neighbour index of the ST-RRT* nodes (internal header of spot::st_rrt).
//
// A kd-tree over 4-D points with leaf buckets: a balanced build splits at the median of the axis of
// largest spread down to leaves of at most kBuildLeaf points; a later point goes into its leaf, and
// a leaf that reaches kLeafCap points is split the same way. When the points have doubled since the
// last balanced build the tree is built again (amortised O(log n) per point), so a tree grown
// outward from its root stays balanced. ST-RRT* adds one point per accepted sample and queries
// twice per sample; nanoflann's dynamic adaptor (a forest of about log2(n) static trees, each
// rebuilt as points arrive and each searched per query) spent about two fifths of an Initial cycle
// there (BM_SpotInitialCycle: 26 M of 66 M instructions).
//
// Exact: a search offers every point whose squared distance could be accepted by the result set
// (any nanoflann-style set with addPoint(d2, id) and worstDist(), such as NearestSet, which accepts
// d2 < worstDist() only), so the answer does not depend on the tree's shape or the offering order.
// The squared distance is summed over the four axes in order, as nanoflann's L2_Simple_Adaptor
// does, so its bits are those nanoflann gave. Pruning: left of a split s along axis a hold values
// <= s, right values >= s; for every point p beyond the splits crossed on the way down,
// |q_a - p_a| >= off_a (the distance from q_a to the nearest crossed split on axis a), and rounding
// is monotone, so p's computed squared distance is at least the same sum of squares over off
// (computed in the same order); a subtree whose sum is >= worstDist() is skipped.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace spot {
namespace st_rrt_detail {

class NodeIndex {
 public:
  using Point = std::array<double, 4>;

  // Drop every point.
  void clear() {
    points_.clear();
    nodes_.clear();
    root_ = -1;
    built_size_ = 0;
  }
  // Replace the contents with points (ids 0 .. n-1), balanced.
  void build(const std::vector<Point>& points) {
    points_ = points;
    rebuild();
  }
  // Add a point; its id is size() before the call.
  void insert(const Point& x) {
    const int id = static_cast<int>(points_.size());
    points_.push_back(x);
    if (points_.size() >= 2 * built_size_ && points_.size() >= 2 * kLeafCap) {
      rebuild();
      return;
    }
    if (root_ < 0) root_ = new_leaf();
    int k = root_;
    while (!nodes_[static_cast<std::size_t>(k)].leaf) {
      const Node& n = nodes_[static_cast<std::size_t>(k)];
      k = x[n.axis] < n.split ? n.left : n.right;
    }
    Node& leaf = nodes_[static_cast<std::size_t>(k)];
    leaf.ids[static_cast<std::size_t>(leaf.count++)] = id;
    if (leaf.count == kLeafCap) split_leaf(k);
  }
  std::size_t size() const { return points_.size(); }

  // Offer to rs (addPoint(d2, id) for d2 < rs.worstDist()) every point it could accept.
  template <class ResultSet>
  void search(ResultSet& rs, const Point& q) const {
    Point off{};
    if (root_ >= 0) search_from(root_, rs, q, off);
  }

  // Squared distance, summed in axis order (nanoflann's L2_Simple_Adaptor).
  static double distance2(const Point& a, const Point& b) {
    double result = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      const double diff = a[i] - b[i];
      result += diff * diff;
    }
    return result;
  }

 private:
  static constexpr int kBuildLeaf = 4;
  static constexpr int kLeafCap = 8;
  struct Node {
    bool leaf = true;
    std::uint8_t axis = 0;
    int left = -1;
    int right = -1;
    double split = 0.0;
    int count = 0;
    std::array<int, kLeafCap> ids{};
  };

  int new_leaf() {
    nodes_.emplace_back();
    return static_cast<int>(nodes_.size()) - 1;
  }
  // Axis of largest spread of the points ids[0 .. n).
  std::size_t widest_axis(const int* ids, std::size_t n) const {
    Point mn = points_[static_cast<std::size_t>(ids[0])];
    Point mx = mn;
    for (std::size_t i = 1; i < n; ++i) {
      const Point& x = points_[static_cast<std::size_t>(ids[i])];
      for (std::size_t a = 0; a < 4; ++a) {
        mn[a] = std::min(mn[a], x[a]);
        mx[a] = std::max(mx[a], x[a]);
      }
    }
    std::size_t axis = 0;
    for (std::size_t a = 1; a < 4; ++a) {
      if (mx[a] - mn[a] > mx[axis] - mn[axis]) axis = a;
    }
    return axis;
  }
  // Partition ids[0 .. n) at the median of the widest axis: ids[0 .. n/2) <= split <= ids[n/2 .. n).
  std::pair<std::size_t, double> median_split(int* ids, std::size_t n) const {
    const std::size_t axis = widest_axis(ids, n);
    int* mid = ids + n / 2;
    std::nth_element(ids, mid, ids + n, [&](int a, int b) {
      return points_[static_cast<std::size_t>(a)][axis] < points_[static_cast<std::size_t>(b)][axis];
    });
    return {axis, points_[static_cast<std::size_t>(*mid)][axis]};
  }
  void rebuild() {
    nodes_.clear();
    std::vector<int> ids(points_.size());
    std::iota(ids.begin(), ids.end(), 0);
    root_ = ids.empty() ? -1 : build_range(ids.data(), ids.size());
    built_size_ = points_.size();
  }
  int build_range(int* ids, std::size_t n) {
    const int k = new_leaf();
    if (n <= static_cast<std::size_t>(kBuildLeaf)) {
      Node& leaf = nodes_[static_cast<std::size_t>(k)];
      std::copy(ids, ids + n, leaf.ids.begin());
      leaf.count = static_cast<int>(n);
      return k;
    }
    const auto [axis, split] = median_split(ids, n);
    const int left = build_range(ids, n / 2);
    const int right = build_range(ids + n / 2, n - n / 2);
    set_inner(k, axis, split, left, right);
    return k;
  }
  void split_leaf(int k) {
    std::array<int, kLeafCap> ids = nodes_[static_cast<std::size_t>(k)].ids;
    const std::size_t n = static_cast<std::size_t>(kLeafCap);
    const auto [axis, split] = median_split(ids.data(), n);
    const int left = new_leaf();
    const int right = new_leaf();
    Node& l = nodes_[static_cast<std::size_t>(left)];
    std::copy(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(n / 2), l.ids.begin());
    l.count = static_cast<int>(n / 2);
    Node& r = nodes_[static_cast<std::size_t>(right)];
    std::copy(ids.begin() + static_cast<std::ptrdiff_t>(n / 2), ids.end(), r.ids.begin());
    r.count = static_cast<int>(n - n / 2);
    set_inner(k, axis, split, left, right);
  }
  void set_inner(int k, std::size_t axis, double split, int left, int right) {
    Node& n = nodes_[static_cast<std::size_t>(k)];
    n.leaf = false;
    n.axis = static_cast<std::uint8_t>(axis);
    n.split = split;
    n.left = left;
    n.right = right;
    n.count = 0;
  }

  // distance2(off, 0): the same sum of squares in the same order.
  static double BoundOf(const Point& off) {
    double result = 0.0;
    for (std::size_t i = 0; i < 4; ++i) result += off[i] * off[i];
    return result;
  }
  // off[a]: a lower bound of |q_a - p_a| over the subtree's points (0 when unknown).
  template <class ResultSet>
  void search_from(int k, ResultSet& rs, const Point& q, Point& off) const {
    const Node& n = nodes_[static_cast<std::size_t>(k)];
    if (n.leaf) {
      for (int i = 0; i < n.count; ++i) {
        const int id = n.ids[static_cast<std::size_t>(i)];
        const double d2 = distance2(q, points_[static_cast<std::size_t>(id)]);
        if (d2 < rs.worstDist()) rs.addPoint(d2, static_cast<std::uint32_t>(id));
      }
      return;
    }
    const double diff = q[n.axis] - n.split;
    search_from(diff < 0.0 ? n.left : n.right, rs, q, off);
    if (!(diff * diff < rs.worstDist())) return;  // the split plane alone rules the far side out
    double& o = off[n.axis];
    const double saved = o;
    o = std::max(saved, std::abs(diff));
    if (BoundOf(off) < rs.worstDist()) search_from(diff < 0.0 ? n.right : n.left, rs, q, off);
    o = saved;
  }

  std::vector<Point> points_;
  std::vector<Node> nodes_;
  int root_ = -1;
  std::size_t built_size_ = 0;
};

}  // namespace st_rrt_detail
}  // namespace spot
