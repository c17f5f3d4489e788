// Index of the ST-RRT* nodes as 4-D points (x, y, z, v_tree t) (internal header of spot::st_rrt).
//
// The tree grows one node per accepted sample and asks, per sample, for the nearest node to a
// random state (often tens of metres away in time) and for the at most 32 nodes within the
// connection radius (about 2 to 3.1 m) of a new one. Before this grid the index was two nanoflann
// kd-trees (an "old" one rebuilt over all nodes when a "recent" one, rebuilt every 32 insertions,
// reached half its size) and a scanned tail of the last 32 nodes: the rebuilds were about a third
// of the index's cost and the generic searches the rest.
//
// Now: a uniform grid of cells of side h over (x, y, v_tree t) (z spans a few metres and has no
// axis), filled incrementally: no rebuilds. A node joins its cell's chunks (below) on add();
// the grid's range grows (and every node is re-bucketed, O(n), a few times per tree) only when a
// node falls outside it, with half the range added as room. append() only stores a node
// (pending, scanned by every search) until rebuild() grids the bulk at once. The cells' count is
// capped (65 536 + 64 n; h doubles beyond it), and a non-finite node or one more than 1e9 cells
// away is "loose" and scanned by every search.
//
// A search sweeps the time slabs outwards from the query's (clamped) slab, within each the y slabs,
// within each row the x slabs, and offers every node of a visited cell to the result set. Each
// sweep stops at the first slab whose lower bound is not below the set's worstDist(); the bound is
// a sum, in x, y, z, t order, of squared gaps from the query to slab extents that are node
// coordinates, with the x, y or z term left out at the outer levels. The query's own slab is
// measured to its least and greatest coordinate; a slab above it to the least coordinate of all
// slabs at or above it, a slab below to the greatest at or below (the slab of a coordinate,
// floor((v - origin) / h) of the rounded quotient, is monotone in it, so the nodes of a slab above
// the query's lie above the query), so that an empty slab never ends a sweep early and the gaps
// only grow along a sweep. A node's squared distance is summed as before (x, y, z, t, as
// nanoflann's L2_Simple_Adaptor did), its rounded terms are no less than the bound's (rounding is
// monotone: a gap to an extent is at most the node's difference, and fl(a + b) grows with a and b),
// so a node is skipped only when its distance is at least worstDist(), which the result sets
// (nearest_set.hpp) allow. The lists are brute force's, ties included, whatever h.
//
// A cell's nodes are stored in chunks of 8 (their coordinates side by side and their ids; a chain
// of chunks per cell, the newest first), and a visited cell's chunk gets its 8 squared distances
// in SSE2 pairs, in the scalar sum's order (dx^2, + dy^2, + dz^2, + dt^2: the same doubles), with
// a mask of those below worstDist() at the chunk's start; only those are offered (the result sets
// decide exactly, and their lists do not depend on the order of the offers). Empty lanes hold NaN,
// which no comparison keeps. Before, a cell was a linked list through the nodes (head_ and a next
// per node), and the searches waited on each next's load: perf put 9 % of the radius search's
// samples on that one load, and the two searches at 29 % of BM_Replay/spot's Initial call. The
// chunks: that call 6.15 -> 5.59 ms CPU (two interleaved rounds of 5), its incremental calls'
// median 0.67 -> 0.59 ms, for 47.2 -> 47.0 M instructions; chunks of 4 or 16 measure the same.
//
// Measured (callgrind, branch rrt-index). The index's operations recorded from BM_Replay/spot (59
// plan calls; bulk loads after pruning, 12 000 insertions, 40 000 searches) and replayed against
// both indexes (same lists; result sets before and after nearest_set.hpp's change): 185.7 -> 138.3
// M instructions, the insertions and re-layouts 61 -> 37 M, the nearest-node searches 31 -> 35 M;
// those of one BM_SpotInitialCycle: 21.8 -> 11.9 M (rebuilds 7.1 -> 2.0 M). In the planner:
// BM_Replay/spot's Initial call 97.5 -> 89.0 M (StRrtStar::plan 38.1 -> 29.9 M),
// BM_SpotInitialCycle's SpotPlanner::plan 56.4 -> 46.6 M; CPU medians (3 interleaved runs of 5, a
// loaded 2-core machine): BM_SpotInitialCycle 8.35 -> 6.80 ms, BM_Replay/spot 137 -> 128 ms,
// BM_StRrtPlan/30/5000 27.5 -> 18.1 ms, BM_StRrtRefine1000 7.81 -> 5.39 ms. Cells of side 3 to 5 m
// (the caller: 1.25 times the largest connection radius, 3.9 m), or time slabs 0.75 to 2 times as
// wide, were within 4 % of each other on the replay's operations. The nearest-node searches (the
// random state is often tens of metres away in time) cost about what the kd-trees' did; the radius
// searches and the insertions less.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace spot {
namespace st_rrt_detail {

class NodeIndex {
 public:
  static constexpr double kDefaultCell = 4.0;
  // Empty index; time coordinates are time_scale * t, cells of side `cell`.
  explicit NodeIndex(double time_scale = 1.0, double cell = kDefaultCell) { clear(time_scale, cell); }
  NodeIndex(const NodeIndex&) = delete;
  NodeIndex& operator=(const NodeIndex&) = delete;

  // Forget every node; later nodes get time coordinate time_scale * t. A positive finite `cell`
  // sets the cells' side (otherwise the last one stays).
  void clear(double time_scale, double cell = 0.0) {
    time_scale_ = time_scale;
    if (cell > 0.0 && std::isfinite(cell)) cell_ = cell;
    h_ = cell_;
    pts_.clear();
    chunks_.clear();
    head_.clear();
    loose_.clear();
    gridded_ = 0;
    zlo_ = kInf;
    zhi_ = -kInf;
  }
  // Node `size()` at (p, t), in the grid at once.
  void add(double x, double y, double z, double t) {
    append(x, y, z, t);
    if (gridded_ + 1 == size() && !head_.empty()) {
      const std::uint32_t id = static_cast<std::uint32_t>(gridded_);
      long s[3];
      if (!slabs(pts_.data() + 4 * gridded_, s)) {
        loose_.push_back(id);
        ++gridded_;
        return;
      }
      if (inside(s)) {
        put(id, s);
        ++gridded_;
        return;
      }
    }
    rebuild();
  }
  // Node `size()` at (p, t), pending (scanned by every search) until the next rebuild().
  void append(double x, double y, double z, double t) { pts_.insert(pts_.end(), {x, y, z, time_scale_ * t}); }
  // Every pending node into the grid (re-laid out when one falls outside it).
  void rebuild() {
    if (gridded_ == size()) return;
    if (!fits_pending()) {
      gridded_ = size();
      layout();
      return;
    }
    for (; gridded_ < size(); ++gridded_) place(static_cast<std::uint32_t>(gridded_));
  }
  std::size_t size() const { return pts_.size() / 4; }
  // The cells' side now (the requested one, doubled while the cells would be too many).
  double cell_size() const { return h_; }
  std::size_t loose() const { return loose_.size(); }
  std::size_t pending() const { return size() - gridded_; }
  // Cells of the grid (0 before the first node is gridded); layouts since the index was made.
  std::size_t cells() const { return head_.size(); }
  std::size_t layouts() const { return layouts_; }

  // Offers nodes to a nanoflann-style result set (addPoint(d2, id) -> false to stop, worstDist()):
  // every node whose squared distance may be below worstDist().
  template <class ResultSet>
  void find(ResultSet& rs, const double* q) const {
    for (std::size_t i = gridded_; i < size(); ++i) {
      if (!offer(rs, q, pts_.data() + 4 * i, static_cast<std::uint32_t>(i))) return;
    }
    if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]))) {
      for (std::size_t i = 0; i < gridded_; ++i) {  // no slab to start from: every node
        if (!offer(rs, q, pts_.data() + 4 * i, static_cast<std::uint32_t>(i))) return;
      }
      return;
    }
    for (std::uint32_t i : loose_) {
      if (!offer(rs, q, pts_.data() + 4 * i, i)) return;
    }
    if (head_.empty()) return;
    // z has no axis: one gap to the gridded nodes' z range.
    const double gz = q[2] < zlo_ ? zlo_ - q[2] : (q[2] > zhi_ ? q[2] - zhi_ : 0.0);
    const double gz2 = gz * gz;
    const Axis& ax = axis_[0];
    const Axis& ay = axis_[1];
    const Axis& at = axis_[2];
    const int cx = ax.clamped(q[0], h_), cy = ay.clamped(q[1], h_), ct = at.clamped(q[3], h_);
    const std::size_t nx = static_cast<std::size_t>(ax.n), nxy = nx * static_cast<std::size_t>(ay.n);
    Sweep(at, q[3], ct, rs, [](double g2) { return g2; }, [&](int it, double gt2) {
      return Sweep(ay, q[1], cy, rs,
                   [&](double g2) {
                     double b = g2;
                     b += gz2;
                     b += gt2;
                     return b;
                   },
                   [&](int iy, double gy2) {
                     const std::uint32_t* row =
                         head_.data() + static_cast<std::size_t>(it) * nxy + static_cast<std::size_t>(iy) * nx;
                     return Sweep(ax, q[0], cx, rs,
                                  [&](double g2) {
                                    double b = g2;
                                    b += gy2;
                                    b += gz2;
                                    b += gt2;
                                    return b;
                                  },
                                  [&](int ix, double /*gx2*/) {
                                    for (std::uint32_t c = row[ix]; c != kNone; c = chunks_[c].next) {
                                      if (!offer_chunk(rs, q, chunks_[c])) return false;
                                    }
                                    return true;
                                  });
                   });
    });
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr std::uint32_t kNone = UINT32_MAX;
  // Nodes more than this many cells from the origin are loose (and |slab| fits a long).
  static constexpr double kMaxSlab = 1e9;

  // Up to kLanes nodes of one cell: coordinates by axis (x, y, z, time_scale * t), NaN in the
  // empty lanes; the next (older) chunk of the cell or kNone.
  static constexpr int kLanes = 8;
  struct Chunk {
    std::array<double, kLanes> x, y, z, t;
    std::array<std::uint32_t, kLanes> id;
    std::uint32_t next = kNone;
    std::uint32_t count = 0;
  };

  // Offers the nodes of chunk c whose squared distance is below worstDist() (read once: the set
  // decides every offer exactly). false when the result set stops the search.
  template <class ResultSet>
  static bool offer_chunk(ResultSet& rs, const double* q, const Chunk& c) {
    alignas(16) double d2[kLanes];
    unsigned below = 0;
    const double worst = rs.worstDist();
#ifdef __SSE2__
    const __m128d qx = _mm_set1_pd(q[0]), qy = _mm_set1_pd(q[1]), qz = _mm_set1_pd(q[2]), qt = _mm_set1_pd(q[3]);
    const __m128d w = _mm_set1_pd(worst);
    for (int j = 0; j < kLanes; j += 2) {
      const __m128d dx = _mm_sub_pd(qx, _mm_loadu_pd(c.x.data() + j));
      const __m128d dy = _mm_sub_pd(qy, _mm_loadu_pd(c.y.data() + j));
      const __m128d dz = _mm_sub_pd(qz, _mm_loadu_pd(c.z.data() + j));
      const __m128d dt = _mm_sub_pd(qt, _mm_loadu_pd(c.t.data() + j));
      __m128d s = _mm_mul_pd(dx, dx);  // 0 + dx^2 is dx^2 (>= +0 or NaN)
      s = _mm_add_pd(s, _mm_mul_pd(dy, dy));
      s = _mm_add_pd(s, _mm_mul_pd(dz, dz));
      s = _mm_add_pd(s, _mm_mul_pd(dt, dt));
      _mm_store_pd(d2 + j, s);
      below |= static_cast<unsigned>(_mm_movemask_pd(_mm_cmplt_pd(s, w))) << j;
    }
#else
    for (int j = 0; j < kLanes; ++j) {
      const double dx = q[0] - c.x[j], dy = q[1] - c.y[j], dz = q[2] - c.z[j], dt = q[3] - c.t[j];
      double s = 0.0;
      s += dx * dx;
      s += dy * dy;
      s += dz * dz;
      s += dt * dt;
      d2[j] = s;
      below |= static_cast<unsigned>(s < worst) << j;
    }
#endif
    for (; below != 0; below &= below - 1) {
      const int j = __builtin_ctz(below);
      if (!rs.addPoint(d2[j], c.id[j])) return false;
    }
    return true;
  }

  // One axis of the grid: slab lo + i (i in [0, n)) holds the coordinates v with
  // floor((v - origin) / h) = lo + i.
  struct Axis {
    double origin = 0.0;
    long lo = 0;
    int n = 0;
    std::vector<double> vmin, vmax;  // the slab's least and greatest coordinate (inf, -inf: empty)
    std::vector<double> up, down;    // the least coordinate in slabs >= i; the greatest in slabs <= i
    // floor((v - origin) / h) as the exact floor of the rounded quotient: monotone in v, so a node
    // in a slab above the query's has a greater coordinate than the query's (and below, smaller).
    double rel(double v, double h) const {
      const double f = (v - origin) / h;
      if (!(std::fabs(f) < 1e15)) return f;
      const double i = static_cast<double>(static_cast<long long>(f));
      return i > f ? i - 1.0 : i;
    }
    int clamped(double v, double h) const {
      const double f = rel(v, h) - static_cast<double>(lo);
      return static_cast<int>(std::clamp(f, 0.0, static_cast<double>(n - 1)));
    }
    void reset() {
      vmin.assign(static_cast<std::size_t>(n), kInf);
      up.assign(static_cast<std::size_t>(n), kInf);
      vmax.assign(static_cast<std::size_t>(n), -kInf);
      down.assign(static_cast<std::size_t>(n), -kInf);
    }
    void sweep_bounds() {
      double m = kInf;
      for (std::size_t i = up.size(); i-- > 0;) up[i] = m = std::min(m, vmin[i]);
      m = -kInf;
      for (std::size_t i = 0; i < down.size(); ++i) down[i] = m = std::max(m, vmax[i]);
    }
    // Coordinate v in slab s (up and down too unless a bulk layout computes them at the end).
    void note(std::size_t s, double v, bool bulk) {
      vmin[s] = std::min(vmin[s], v);
      vmax[s] = std::max(vmax[s], v);
      if (bulk) return;
      for (std::size_t i = s + 1; i-- > 0 && up[i] > v;) up[i] = v;
      for (std::size_t i = s; i < down.size() && down[i] < v; ++i) down[i] = v;
    }
  };

  // Visits the slabs of axis a around slab c (the query coordinate v's, clamped): c itself when it
  // holds nodes, then upwards, then downwards, each direction while bound(gap^2) < worstDist()
  // (the gaps grow away from c, so the first slab beyond ends the direction). body(i, gap^2)
  // returns false to end the whole search; so does Sweep then.
  template <class ResultSet, class Bound, class Body>
  static bool Sweep(const Axis& a, double v, int c, const ResultSet& rs, Bound bound, Body body) {
    const double lo = a.vmin[static_cast<std::size_t>(c)], hi = a.vmax[static_cast<std::size_t>(c)];
    if (lo <= hi) {
      const double g = v < lo ? lo - v : (v > hi ? v - hi : 0.0);
      const double g2 = g * g;
      if (bound(g2) < rs.worstDist() && !body(c, g2)) return false;
    }
    for (int i = c + 1; i < a.n; ++i) {
      const double g = a.up[static_cast<std::size_t>(i)] - v;  // >= 0 (inf past the last node)
      const double g2 = g * g;
      if (!(bound(g2) < rs.worstDist())) break;
      if (!body(i, g2)) return false;
    }
    for (int i = c - 1; i >= 0; --i) {
      const double g = v - a.down[static_cast<std::size_t>(i)];
      const double g2 = g * g;
      if (!(bound(g2) < rs.worstDist())) break;
      if (!body(i, g2)) return false;
    }
    return true;
  }

  // Node p (id) to the result set when its squared distance is below worstDist(). The sum after x
  // and y is a lower bound of the whole: a node it already puts beyond is skipped unsummed.
  template <class ResultSet>
  static bool offer(ResultSet& rs, const double* q, const double* p, std::uint32_t id) {
    const double worst = rs.worstDist();
    const double dx = q[0] - p[0], dy = q[1] - p[1];
    double d2 = 0.0;
    d2 += dx * dx;
    d2 += dy * dy;
    if (!(d2 < worst)) return true;
    const double dz = q[2] - p[2], dt = q[3] - p[3];
    d2 += dz * dz;
    d2 += dt * dt;
    if (d2 < worst) return rs.addPoint(d2, id);
    return true;
  }

  static bool finite_node(const double* p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3]);
  }
  // The slabs of node p on the x, y and t axes; false when it is loose.
  bool slabs(const double* p, long* s) const {
    if (!finite_node(p)) return false;
    const double c[3] = {p[0], p[1], p[3]};
    for (int d = 0; d < 3; ++d) {
      const double f = axis_[d].rel(c[d], h_);
      if (!(std::fabs(f) < kMaxSlab)) return false;
      s[d] = static_cast<long>(f);
    }
    return true;
  }
  bool inside(const long* s) const {
    for (int d = 0; d < 3; ++d) {
      if (s[d] < axis_[d].lo || s[d] >= axis_[d].lo + axis_[d].n) return false;
    }
    return true;
  }
  bool fits_pending() const {
    if (head_.empty()) return false;
    for (std::size_t id = gridded_; id < size(); ++id) {
      long s[3];
      if (slabs(pts_.data() + 4 * id, s) && !inside(s)) return false;
    }
    return true;
  }
  void place(std::uint32_t id) {
    long s[3];
    if (!slabs(pts_.data() + 4 * id, s)) {
      loose_.push_back(id);
      return;
    }
    put(id, s);
  }
  void put(std::uint32_t id, const long* s) {
    const double* p = pts_.data() + 4 * id;
    const double c[3] = {p[0], p[1], p[3]};
    std::size_t cell = 0, stride = 1;
    for (int d = 0; d < 3; ++d) {
      Axis& a = axis_[d];
      const std::size_t i = static_cast<std::size_t>(s[d] - a.lo);
      a.note(i, c[d], bulk_);
      cell += i * stride;
      stride *= static_cast<std::size_t>(a.n);
    }
    zlo_ = std::min(zlo_, p[2]);
    zhi_ = std::max(zhi_, p[2]);
    std::uint32_t h = head_[cell];
    if (h == kNone || chunks_[h].count == kLanes) {
      Chunk fresh;
      constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
      fresh.x.fill(kNaN);
      fresh.y.fill(kNaN);
      fresh.z.fill(kNaN);
      fresh.t.fill(kNaN);
      fresh.id.fill(kNone);
      fresh.next = h;
      h = head_[cell] = static_cast<std::uint32_t>(chunks_.size());
      chunks_.push_back(fresh);
    }
    Chunk& ch = chunks_[h];
    const std::uint32_t j = ch.count++;
    ch.x[j] = p[0];
    ch.y[j] = p[1];
    ch.z[j] = p[2];
    ch.t[j] = p[3];
    ch.id[j] = id;
  }
  // Sizes the axes to the gridded nodes' slabs, with half their range (at least 2 slabs) of room
  // on each side, coarsening the cells while they would be too many, and re-buckets every node.
  void layout() {
    ++layouts_;
    if (head_.empty()) {
      for (std::size_t id = 0; id < size(); ++id) {  // the origin: the first finite node
        const double* p = pts_.data() + 4 * id;
        if (finite_node(p)) {
          axis_[0].origin = p[0];
          axis_[1].origin = p[1];
          axis_[2].origin = p[3];
          break;
        }
      }
    }
    for (;;) {
      long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      bool any = false;
      for (std::size_t id = 0; id < size(); ++id) {
        long s[3];
        if (!slabs(pts_.data() + 4 * id, s)) continue;
        for (int d = 0; d < 3; ++d) {
          lo[d] = any ? std::min(lo[d], s[d]) : s[d];
          hi[d] = any ? std::max(hi[d], s[d] + 1) : s[d] + 1;
        }
        any = true;
      }
      double count = 1.0;
      long width[3];
      for (int d = 0; d < 3; ++d) {
        const long pad = std::max<long>(2, (hi[d] - lo[d]) / 2);
        lo[d] -= pad;
        width[d] = hi[d] - lo[d] + pad;
        count *= static_cast<double>(width[d]);
      }
      if (count <= 65536.0 + 64.0 * static_cast<double>(size())) {
        for (int d = 0; d < 3; ++d) {
          axis_[d].lo = lo[d];
          axis_[d].n = static_cast<int>(width[d]);
        }
        break;
      }
      h_ *= 2.0;
    }
    head_.assign(static_cast<std::size_t>(axis_[0].n) * static_cast<std::size_t>(axis_[1].n) *
                     static_cast<std::size_t>(axis_[2].n),
                 kNone);
    chunks_.clear();
    for (Axis& a : axis_) a.reset();
    zlo_ = kInf;
    zhi_ = -kInf;
    loose_.clear();
    bulk_ = true;
    for (std::size_t id = 0; id < size(); ++id) place(static_cast<std::uint32_t>(id));
    bulk_ = false;
    for (Axis& a : axis_) a.sweep_bounds();
  }

  double time_scale_ = 1.0;
  double cell_ = kDefaultCell;  // the requested side
  double h_ = kDefaultCell;     // the side now
  std::vector<double> pts_;     // x, y, z, time_scale * t per node
  std::size_t gridded_ = 0;     // nodes [0, gridded_) are in the grid or loose; the rest pending
  std::vector<std::uint32_t> head_;   // per cell (x fastest, then y, then t): its newest chunk or kNone
  std::vector<Chunk> chunks_;         // the cells' nodes
  std::vector<std::uint32_t> loose_;  // scanned by every search
  Axis axis_[3];                      // x, y, time_scale * t
  double zlo_ = kInf, zhi_ = -kInf;   // the gridded nodes' z range
  bool bulk_ = false;                 // in layout(): up and down computed at the end
  std::size_t layouts_ = 0;
};

}  // namespace st_rrt_detail
}  // namespace spot
