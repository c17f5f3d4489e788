// Index of the ST-RRT* nodes as 4-D points (x, y, z, v_tree t) (internal header of spot::st_rrt).
//
// The tree grows one node per accepted sample and asks, per sample, for the nearest node and for
// the nodes near a new one. nanoflann's dynamic index (KDTreeSingleIndexDynamicAdaptor) keeps a
// forest of log2(capacity) trees, rebuilt on insertion like a binary counter, and searches every
// tree of it. This index has three parts, all searched by every query:
//   * the old tree: a nanoflann kd-tree over the first nodes, rebuilt over all nodes when the
//     recent part reaches half its size (each node enters it 2 to 3 times);
//   * the recent tree: a nanoflann kd-tree over the nodes after those, rebuilt every kScanned
//     insertions (so a node enters it about n / 64 times: 9 at 3 000 nodes, where refinement
//     pauses; the scheme would grow quadratically far beyond that);
//   * the scanned tail: the last (fewer than kScanned) nodes, tested one by one.
// BM_Replay/spot (callgrind, session 10): SpotPlanner::plan 1 439 -> 1 397 M instructions, the
// refinement (StRrtStar::refine) 118 -> 100 M; BM_SpotInitialCycle 59.3 -> 56.9 M. One tree plus
// a tail of 2 sqrt(n) or 4 sqrt(n) nodes cost about as much in the initial cycle and grows with n.
//
// The results are those of an exact search: every node is offered to the result set by the same
// rule as nanoflann's leaves (its squared distance, summed over x, y, z, t in that order as
// nanoflann's L2_Simple_Adaptor does, if below the set's worstDist()), and the result sets
// (nearest_set.hpp) prune with a margin over the rounding of nanoflann's bounds and order by
// (distance, id), so the lists are brute force's whatever the trees' shapes.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

// nanoflann 1.4 trips -Wmaybe-uninitialized on its own root_bbox copy; the member is set before use.
#if defined(__GNUC__) && !defined(__clang__)  // GCC's warning; Clang has no such group
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <nanoflann.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace spot {
namespace st_rrt_detail {

class NodeIndex {
 public:
  // Empty index; time coordinates are time_scale * t.
  explicit NodeIndex(double time_scale = 1.0) : time_scale_(time_scale) {}
  NodeIndex(const NodeIndex&) = delete;
  NodeIndex& operator=(const NodeIndex&) = delete;

  // Forget every node; later nodes get time coordinate time_scale * t.
  void clear(double time_scale) {
    time_scale_ = time_scale;
    pts_.clear();
    old_.clear();
    recent_.clear();
  }
  // Node `size()` at (p, t). The recent tree is rebuilt every kScanned nodes; the old tree takes
  // all nodes when the recent one reaches half its size.
  void add(double x, double y, double z, double t) {
    append(x, y, z, t);
    if (size() - recent_.end() < kScanned) return;
    if (recent_.end() - old_.end() + kScanned >= std::max<std::size_t>(old_.end() / 2, kScanned)) {
      rebuild();
    } else {
      recent_.build(pts_.data(), old_.end(), size());
    }
  }
  // Node `size()` at (p, t), outside the trees until the next rebuild() (bulk loads).
  void append(double x, double y, double z, double t) {
    pts_.insert(pts_.end(), {x, y, z, time_scale_ * t});
    old_.repoint(pts_.data());  // the trees read their points from here (the vector may have moved)
    recent_.repoint(pts_.data());
  }
  // Every node in the old tree now (after a bulk of append() calls).
  void rebuild() {
    old_.build(pts_.data(), 0, size());
    recent_.build(pts_.data(), size(), size());
  }
  std::size_t size() const { return pts_.size() / 4; }
  // Nodes in the old tree, in the recent tree (the rest are scanned).
  std::size_t in_old_tree() const { return old_.end(); }
  std::size_t in_recent_tree() const { return recent_.end() - old_.end(); }
  // Offers every node to a nanoflann-style result set (addPoint(d2, id), worstDist()).
  template <class ResultSet>
  void find(ResultSet& rs, const double* q) const {
    old_.find(rs, q);
    recent_.find(rs, q);
    for (std::size_t i = recent_.end(); i < size(); ++i) {
      // The sum after x and y is a lower bound of the whole (the terms are >= 0 and rounding is
      // monotone): a node it already puts beyond the worst distance is skipped unsummed.
      const double* p = pts_.data() + 4 * i;
      const double worst = rs.worstDist();
      const double dx = q[0] - p[0], dy = q[1] - p[1];
      double d2 = 0.0;
      d2 += dx * dx;
      d2 += dy * dy;
      if (!(d2 < worst)) continue;
      const double dz = q[2] - p[2], dt = q[3] - p[3];
      d2 += dz * dz;
      d2 += dt * dt;
      if (d2 < worst && !rs.addPoint(d2, static_cast<std::uint32_t>(i))) return;
    }
  }

 private:
  // Nodes scanned one by one before they enter the recent tree.
  static constexpr std::size_t kScanned = 32;
  // Leaves of 8 nodes: BM_SpotInitialCycle measured 79.9 / 75.4 / 73.6 / 74.0 M instructions at
  // leaf sizes 32 / 16 / 8 / 4 with the dynamic index (the 32-nearest searches dominate).
  static constexpr std::size_t kLeafSize = 8;

  // nanoflann's view of the nodes [begin, begin + count) (its index i is node begin + i).
  struct Cloud {
    const double* pts = nullptr;
    std::size_t begin = 0, count = 0;
    std::size_t kdtree_get_point_count() const { return count; }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[4 * (begin + i) + d]; }
    template <class Box>
    bool kdtree_get_bbox(Box& /*bb*/) const { return false; }
  };
  // A result set that reports the tree's index i as node begin + i.
  template <class ResultSet>
  struct Shifted {
    ResultSet& rs;
    std::uint32_t begin;
    bool addPoint(double d2, std::uint32_t i) { return rs.addPoint(d2, begin + i); }
    double worstDist() const { return rs.worstDist(); }
    bool full() const { return rs.full(); }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 4,
                                                   std::uint32_t>;
  // One kd-tree over a range of the nodes.
  class Part {
   public:
    void clear() { cloud_.begin = cloud_.count = 0; }
    void repoint(const double* pts) { cloud_.pts = pts; }
    void build(const double* pts, std::size_t begin, std::size_t end) {
      cloud_.pts = pts;
      cloud_.begin = begin;
      cloud_.count = end - begin;
      if (cloud_.count == 0) return;
      if (!tree_) {
        tree_ = std::make_unique<Tree>(4, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
      } else {
        tree_->buildIndex();
      }
    }
    std::size_t end() const { return cloud_.begin + cloud_.count; }
    template <class ResultSet>
    void find(ResultSet& rs, const double* q) const {
      if (cloud_.count == 0) return;
      Shifted<ResultSet> shifted{rs, static_cast<std::uint32_t>(cloud_.begin)};
      tree_->findNeighbors(shifted, q, nanoflann::SearchParams());
    }

   private:
    Cloud cloud_;
    std::unique_ptr<Tree> tree_;
  };

  double time_scale_;
  std::vector<double> pts_;  // x, y, z, time_scale * t per node
  Part old_, recent_;
};

}  // namespace st_rrt_detail
}  // namespace spot
