// Result set of the ST-RRT* neighbour searches (internal header of spot::st_rrt).
//
// The choose-parent and rewire steps take the at most max_neighbours nodes nearest to a new node in
// (x, y, z, v_tree t) within the connection radius, nearest first with ties by node id. Collecting
// every node in the radius (often hundreds) and sorting them was a tenth of a trial's planning;
// this set keeps only the best `cap` while nanoflann searches and lets it prune at the cap-th
// distance once full. The list is the same as collect, sort by (d2, id), truncate.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace spot {
namespace st_rrt_detail {

// A nanoflann result set ordered by (squared distance, id) keeping at most `cap` entries with
// d2 < r2. Once full, the search prunes at the cap-th distance, one ulp up, so that a point at
// exactly that distance but with a smaller id is still offered.
class NearestSet {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;
  using Item = std::pair<std::uint32_t, double>;
  NearestSet(double r2, std::size_t cap, std::vector<Item>* out) : r2_(r2), cap_(cap), out_(out) { init(); }
  void init() {
    out_->clear();
    worst_ = cap_ == 0 ? -1.0 : r2_;  // cap 0: prune everything
  }
  std::size_t size() const { return out_->size(); }
  bool full() const { return true; }
  bool addPoint(double dist, std::uint32_t index) {
    if (!(dist < r2_) || cap_ == 0) return true;
    const Item item{index, dist};
    if (out_->size() == cap_ && !Before(item, out_->back())) return true;
    out_->insert(std::upper_bound(out_->begin(), out_->end(), item, Before), item);
    if (out_->size() > cap_) out_->pop_back();
    if (out_->size() == cap_) worst_ = NextUp(out_->back().second);
    return true;
  }
  // Read at every node of the search, so kept in a member rather than recomputed.
  double worstDist() const { return worst_; }

 private:
  // std::nextafter(x, +inf) for the finite x >= 0 stored here (0 included): the next bit pattern.
  static double NextUp(double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    ++u;
    std::memcpy(&x, &u, sizeof u);
    return x;
  }
  static bool Before(const Item& a, const Item& b) {
    return a.second < b.second || (a.second == b.second && a.first < b.first);
  }
  double r2_;
  std::size_t cap_;
  std::vector<Item>* out_;
  double worst_ = -1.0;
};

}  // namespace st_rrt_detail
}  // namespace spot
