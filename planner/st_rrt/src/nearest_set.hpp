// Result set of the ST-RRT* neighbour searches (internal header of spot::st_rrt).
//
// The choose-parent and rewire steps take the at most max_neighbours nodes nearest to a new node in
// (x, y, z, v_tree t) within the connection radius, nearest first with ties by node id. Collecting
// every node in the radius (often hundreds) and sorting them was a tenth of a trial's planning;
// this set keeps only the best `cap` while nanoflann searches and lets it prune at the cap-th
// distance once full. The list is the same as collect, sort by (d2, id), truncate.
//
// nanoflann prunes a subtree when its lower bound on the distance exceeds worstDist(); the bound
// is updated incrementally (mindist + cut - dst) and can round a few ulps above the true distance
// of a node inside. A node tied with the worst entry, or a few ulps under it, could then be skipped
// (a review found 240 of 3 million lists on uneven lattices differing from brute force, with the
// old dynamic index as with this one). worstDist() therefore lies a margin above the worst
// distance (Slack): the subtree is searched, and addPoint() decides exactly. The grid index
// (node_index.hpp) relies only on this contract: a point is skipped when its distance is at least
// worstDist(). addPoint() shifts the entries after the new one by hand (vector::insert and
// upper_bound cost twice as much on lists of 10 to 32: the radius searches recorded from
// BM_Replay/spot, 108.6 -> 92.2 M instructions with the kd-tree index).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace spot {
namespace st_rrt_detail {

// A nanoflann result set ordered by (squared distance, id) keeping at most `cap` entries with
// d2 < r2. Once full, the search prunes a margin above the cap-th distance (Slack), so that a point
// at that distance but with a smaller id is still offered.
class NearestSet {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;
  using Item = std::pair<std::uint32_t, double>;
  NearestSet(double r2, std::size_t cap, std::vector<Item>* out) : r2_(r2), cap_(cap), out_(out) { init(); }
  void init() {
    out_->clear();
    worst_ = cap_ == 0 ? -1.0 : Slack(r2_);  // cap 0: prune everything
  }
  std::size_t size() const { return out_->size(); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (!(dist < r2_) || cap_ == 0) return true;
    const Item item{index, dist};
    std::vector<Item>& v = *out_;
    std::size_t i = v.size();
    if (i == cap_) {
      if (!Before(item, v[i - 1])) return true;
      --i;  // the last entry drops out
    } else {
      v.emplace_back();
    }
    // Insertion after every entry not after item (upper_bound's place), shifting the rest.
    for (; i > 0 && Before(item, v[i - 1]); --i) v[i] = v[i - 1];
    v[i] = item;
    if (v.size() == cap_) worst_ = Slack(v.back().second);
    return true;
  }
  // Read at every node of the search, so kept in a member rather than recomputed.
  double worstDist() const { return worst_; }
  // The pruning distance for a worst squared distance d2 >= 0: above it by a relative 1e-9 and an
  // absolute 1e-12 m^2 (far above the rounding of the bound, far below any distance that matters).
  static double Slack(double d2) { return d2 * (1.0 + 1e-9) + 1e-12; }

 private:
  static bool Before(const Item& a, const Item& b) {
    return a.second < b.second || (a.second == b.second && a.first < b.first);
  }
  double r2_;
  std::size_t cap_;
  std::vector<Item>* out_;
  double worst_ = -1.0;
};

// The nearest node: the least (squared distance, id), whatever order the search offers the nodes
// in (nanoflann's KNNResultSet keeps the first found of equal distances), pruning with the same
// margin as NearestSet. size() is 0 until a node is offered.
class NearestOne {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;
  std::size_t size() const { return id_ == UINT32_MAX ? 0 : 1; }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < d2_ || (dist == d2_ && index < id_)) {
      d2_ = dist;
      id_ = index;
      worst_ = NearestSet::Slack(dist);
    }
    return true;
  }
  double worstDist() const { return worst_; }
  std::uint32_t id() const { return id_; }

 private:
  double d2_ = std::numeric_limits<double>::infinity();
  double worst_ = std::numeric_limits<double>::infinity();
  std::uint32_t id_ = UINT32_MAX;
};

}  // namespace st_rrt_detail
}  // namespace spot
