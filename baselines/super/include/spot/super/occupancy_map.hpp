// Probabilistic occupancy grid with ray-cast clearing, as the SUPER baseline uses it (Ren et al.,
// "Safety-assured high-speed navigation for MAVs", Science Robotics 2025, whose ROG-Map fuses every
// scan into a log-odds grid; docs/baselines.md "SUPER").
//
// Model (decided here, documented in the .cpp): every cell holds a log-odds value and a "seen" flag.
// Per scan each cell receives at most one update, as in ROG-Map: +n * l_hit when n returns end in
// it, otherwise -m * l_miss when m rays pass through it (3-D DDA, Amanatides and Woo 1987, from the
// sensor origin to each hit; the hit cell itself is not cleared). Values are clamped to [l_min, l_max]. A cell is
//   unknown     when no ray ever touched it,
//   occupied    when seen and log-odds >= l_occupied,
//   known free  when seen and log-odds <  l_occupied.
// SUPER is a static-world planner: a moving obstacle leaves occupied cells behind until later rays
// clear them (that is the baseline's weakness among moving obstacles, reproduced on purpose).
//
// The grid also keeps, per cell, the number of occupied cells within the inflation radius, updated
// incrementally when a cell changes between occupied and not occupied, so "is this cell within the
// robot radius of an obstacle" is one array read.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "spot/core/types.hpp"

namespace spot::super {

// Integer cell coordinates.
using Index3 = std::array<int, 3>;

// n values of a trivial type, all bits zero at first (the value of 0, 0.0f and of a zero record),
// from pages the system zeroes when first touched: a super-5 map is 2.3 M cells of 16 bytes, and
// filling its arrays with std::vector::assign wrote every page (3 % of BM_Replay/super_5's time,
// page faults included) though the vehicle's sensor never reaches many of them. Large arrays ask
// for transparent huge pages: a ray's cells are spread over megabytes (one 4 KB page fault per
// touched page and TLB misses in cast; BM_Replay/super_5 with --benchmark_min_time=2 went from
// 449 and 458 to 423 and 430 ms CPU with 2 MB pages). Not copyable.
template <typename T>
class ZeroedArray {
 public:
  ZeroedArray() = default;
  explicit ZeroedArray(std::size_t n);
  ~ZeroedArray();
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  ZeroedArray(ZeroedArray&& o) noexcept : data_(o.data_), n_(o.n_) {
    o.data_ = nullptr;
    o.n_ = 0;
  }
  ZeroedArray& operator=(ZeroedArray&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(n_, o.n_);
    return *this;
  }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return n_; }

 private:
  T* data_ = nullptr;
  std::size_t n_ = 0;
};

// What the map knows about a cell.
enum class CellState : std::uint8_t { kUnknown, kFree, kOccupied };
// Name of a cell state.
const char* to_string(CellState s);

// Parameters of the occupancy map (probabilities as in ROG-Map's defaults).
struct OccupancyMapOptions {
  // Cell edge [m].
  double resolution_m = 0.1;
  // Probability assigned by a hit and by a pass-through (inverse sensor model).
  double p_hit = 0.70;
  double p_miss = 0.35;
  // Clamping probabilities.
  double p_min = 0.12;
  double p_max = 0.97;
  // A seen cell at or above this probability is occupied.
  double p_occupied = 0.70;
  // Cells whose centre lies within this distance of an occupied cell's centre are "inflated" [m]
  // (SUPER: robot radius; the planner adds the half cell diagonal).
  double inflation_radius_m = 0.3;
  // Rays are cut at this length; a cut ray clears its cells but marks no hit [m].
  double max_ray_range_m = 6.0;
  // As ROG-Map (ProbMap::probabilisticMapFromCache): a cell hit by n returns of one scan gains
  // n * l_hit, a cell crossed by m rays and hit by none gains m * l_miss. Off: one l_hit or one
  // l_miss per scan and cell whatever the ray count.
  bool weight_by_ray_count = true;
};

// A dense grid over a fixed box. Not thread-safe; one per planner instance.
class OccupancyMap {
 public:
  // A map covering `extent` (rounded outward to whole cells), everything unknown.
  OccupancyMap(const Aabb& extent, const OccupancyMapOptions& options = {});

  // Fuse one scan: a ray from `origin` to every hit (the hit cell is marked occupied) and to every
  // end of `free_rays` (points reached by beams that returned nothing: cleared, no hit). Parts of
  // rays outside the map are ignored.
  void integrate_scan(const Vec3& origin, const std::vector<Vec3>& hits,
                      const std::vector<Vec3>& free_rays = {});

  // Record the cells whose centres lie within radius_m of `center` as observed free (one
  // pass-through update each, in the current scan's bookkeeping): the vehicle's own body volume,
  // which the sensor cannot see but which holds no obstacle while the vehicle is there.
  void clear_sphere(const Vec3& center, double radius_m);

  // State of a cell (outside the map: unknown).
  CellState state(const Index3& c) const;
  // State of the cell containing p.
  CellState state_at(const Vec3& p) const { return state(index_of(p)); }
  // Log-odds of a cell (0 when outside or unknown).
  double log_odds(const Index3& c) const;
  // True when an occupied cell lies within the inflation radius (outside the map: false).
  bool inflated(const Index3& c) const { return in_map(c) && inflated_[flat(c)] > 0; }
  // True when the cell is neither occupied-inflated nor outside the map.
  bool traversable(const Index3& c) const { return in_map(c) && !inflated(c); }

  // Cell containing p (may be outside the map).
  Index3 index_of(const Vec3& p) const {
    const double inv = 1.0 / options_.resolution_m;
    return {static_cast<int>(std::floor((p.x() - origin_.x()) * inv)),
            static_cast<int>(std::floor((p.y() - origin_.y()) * inv)),
            static_cast<int>(std::floor((p.z() - origin_.z()) * inv))};
  }
  // Centre of a cell [m].
  Vec3 center_of(const Index3& c) const {
    return origin_ + options_.resolution_m * Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
  }
  // True when the cell lies inside the map.
  bool in_map(const Index3& c) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < dims_[0] && c[1] < dims_[1] && c[2] < dims_[2];
  }
  // Cells per axis.
  const Index3& dims() const { return dims_; }
  // Lower corner of the map [m].
  const Vec3& origin() const { return origin_; }
  // Cell edge [m].
  double resolution() const { return options_.resolution_m; }
  // Options in use.
  const OccupancyMapOptions& options() const { return options_; }
  // Scans fused so far.
  int scans() const { return static_cast<int>(scan_id_); }

  // Centres of occupied cells inside box [m].
  std::vector<Vec3> occupied_centers(const Aabb& box) const;
  // Centres of occupied cells and of unknown cells that touch a seen cell (6-neighbourhood) or the
  // map edge inside box: the obstacles of a corridor restricted to known-free space. The unknown
  // region's interior is omitted: a convex set grown from known-free space meets its boundary first.
  // Unknown cells with known-free cells within four cells above and below (gaps between two lidar
  // beams that both passed freely) are not reported. A cell's verdict is kept until the map next
  // changes (SUPER asks for many overlapping boxes per planning cycle), so the call is const but
  // not thread-safe (as the whole map).
  std::vector<Vec3> occupied_and_unknown_boundary_centers(const Aabb& box) const;

 private:
  // Flat index of an in-map cell.
  std::int64_t flat(const Index3& c) const {
    return (static_cast<std::int64_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  }
  // Add delta to the inflation counter of every cell within the inflation radius of c.
  void inflate(const Index3& c, int delta);
  // Ray from a to b: every in-map cell it passes gets a pass-through this scan; with mark_hit the
  // ray ends before b's cell (its return, which integrate_scan counts as a hit).
  void cast(const Vec3& a, const Vec3& b, bool mark_hit);
  // Count a hit or a pass-through of an in-map cell in the current scan.
  void touch(std::int64_t i, bool hit);
  // Coordinates of the in-map cell with flat index i.
  Index3 cell_of(std::int64_t i) const;
  // Apply one update to in-map cell i (tracks occupied transitions).
  void update(std::int64_t i, double delta);
  // True when an in-map cell is seen and not occupied.
  bool known_free(std::int64_t i) const;
  // True when an in-map cell has known-free cells within a beam gap both below and above it.
  bool between_free_beams(int x, int y, int z) const;
  // The rule of occupied_and_unknown_boundary_centers for one in-map cell (i = flat({x, y, z})).
  bool occupied_or_unknown_boundary(int x, int y, int z, std::int64_t i) const;
  // Forget the verdicts of occupied_and_unknown_boundary_centers (the map changed).
  void forget_boundary_verdicts();

  OccupancyMapOptions options_;
  Vec3 origin_ = Vec3::Zero();
  Index3 dims_ = {0, 0, 0};
  double l_hit_ = 0.0, l_miss_ = 0.0, l_min_ = 0.0, l_max_ = 0.0, l_occ_ = 0.0;
  ZeroedArray<float> log_odds_;
  ZeroedArray<std::uint8_t> seen_;
  ZeroedArray<std::uint16_t> inflated_;
  // Per cell: a stamp (scan_id << 1 | hit) so a cell gets one update per scan, and the returns ending in / rays crossing each cell in the current scan (valid where mark is
  // current). One 8-byte record per cell: a ray's visit reads and writes one cache line, not three
  // (the grid is megabytes, and most of a cast's time was waiting for these loads).
  struct ScanCell {
    std::uint32_t mark;
    std::uint16_t hits;
    std::uint16_t misses;
  };
  ZeroedArray<ScanCell> scan_;
  // Cells touched by the current scan.
  std::vector<std::int64_t> touched_;
  std::uint32_t scan_id_ = 0;
  // Offsets of the inflation kernel, its reach per axis [cells] and its offsets as flat indices
  // (valid for a cell whose whole kernel box lies in the map).
  std::vector<Index3> kernel_;
  int kernel_reach_ = 0;
  std::vector<std::int64_t> kernel_flat_;
  // Verdicts of occupied_or_unknown_boundary since the map last changed, per cell: 0 not known,
  // 1 not reported, 2 reported; and the cells that hold one (to forget them). In a super-5 replay
  // (BM_Replay/super_5) the boundary scan asked about the same cells again and again: the line of
  // sight test (`seen`) of the joint backup grows a box from the vehicle to each sample of the
  // trajectory, about 37 boxes per cycle.
  mutable ZeroedArray<std::uint8_t> boundary_verdict_;
  mutable std::vector<std::int64_t> boundary_verdict_cells_;
};

// Every cell a segment a-b passes through, in order from a's cell to b's cell, by 3-D DDA
// (Amanatides and Woo) on the grid with lower corner `grid_origin` and cell edge `resolution_m`.
// Cells are unbounded (no map extent). `visit` returns false to stop early.
void TraverseSegment(const Vec3& a, const Vec3& b, const Vec3& grid_origin, double resolution_m,
                     const std::function<bool(const Index3&)>& visit);

}  // namespace spot::super
