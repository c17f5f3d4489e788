// Spatio-temporal hash grid of moving points (SPOT paper, Sec. III-B, Algorithms 1 and 2).
//
// Build (Alg. 1): every dynamic point (p, v) is propagated under constant velocity to the bin times
// t_k = t_start + k * time_bin_s, k = 0 .. K-1 with K = round(horizon_s / time_bin_s) + 1, and stored
// in bin k under the cell floor(p(t_k) / c) (floor, so negative coordinates work; SPOT's code
// truncates toward zero, a bug). Note: Alg. 1 line 6 bins the unpropagated p; we bin p(t), which is
// what line 7 stores and what Alg. 2 expects.
//
// Query (Alg. 2) at (q, t): the nearest bin k = round((t - t_start) / time_bin_s) clamped to
// [0, K-1] (queries before t_start or after the horizon use the first or last bin); then the
// 3 x 3 x 3 cells around floor(q / c) are scanned.
//
// Contract of the returned distance d (c = cell_size_m), with D the exact distance from q to the
// nearest point propagated to bin k:
//   * if D < c, then d == D exactly (every point closer than c lies in the 27 scanned cells);
//   * otherwise d == c, a lower bound of D ("at least the cell size");
//   * if the grid holds no points at all, d == +infinity.
//
// With a cap (query(q, t, cap_m)) the search radius is min(c, cap): exact below it, that value
// otherwise; threshold tests (is D < 0.5 m?) are then much cheaper than a full query.
//
// Storage is flat: per bin, the point indices are sorted by cell (x, y, z lexicographic); inside a
// cell they are in Morton order of c/4 sub-cells. A cell's record holds its points' coordinates
// relative to the cell's lower corner, quantised to c / 8192 in 16-bit integers, in blocks of 8,
// then their indices (one record per cell). A query screens points by their exact integer squared
// distances with a proven margin and computes the exact double distance only for the few that
// pass, so the distances are bit-identical to the closed form p + v * (k * time_bin_s)
// recomputed from the one shared (p, v) array. Every cell carries the 16-bit box of its points; a
// query scans its own cell first, then the (at most 26) non-empty neighbour cells not excluded by
// q's distance to the faces of its cell or by their box, nearest box first. A dense
// cell table over the bin's bounding box of cells grown by one cell holds, per cell, a word of its
// non-empty neighbour cells, so finding the candidates is one read (a sorted key array with
// binary search is the fallback for bins whose grown box would exceed max_dense_cells_per_bin).
// Exact ties go to the point the earlier sequential scan kept (nearest cell box first, then table
// order, then stored order): see Nearest in the .cpp. A built bin holds about 63 kB at 5 151 points
// (122 kB with the earlier float records with chunk boxes, 70 kB with chunks of indices that read
// the positions from the (p, v) array).
//
// Bins are built lazily: build() stores (p, v) and the bin count; bin k is sorted on its first
// query (std::call_once, so concurrent const queries stay safe). A cycle that queries a few bins
// pays for those only; the contents of a bin, and so every query result, are the same as an eager
// build's. prepare_all_bins() builds every bin up front (tests, benchmarks of the full cost).
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "spot/core/types.hpp"

namespace spot {

namespace detail {
// 16 bytes of a hash-grid bin's cell records (StHashGrid::Unit).
struct alignas(16) StGridUnit {
  std::uint32_t u[4];
};
}  // namespace detail

// Parameters of the hash grid (defaults: docs/spot.md).
struct StHashGridOptions {
  // Spatial cell size c [m].
  double cell_size_m = 2.0;
  // Time resolution of the bins [s].
  double time_bin_s = 0.1;
  // Prediction horizon from t_start [s] (bins cover [t_start, t_start + horizon_s]).
  double horizon_s = 8.0;
  // Largest dense cell table per bin (cells of the bin's box of cells grown by one cell on each
  // side); larger bins use the sparse sorted-key fallback.
  std::int64_t max_dense_cells_per_bin = 1 << 16;
  // The first this many queries of a bin scan every point (same distances, see the file comment)
  // instead of building the bin; the next query builds it. In a 30-obstacle SPOT trial (about
  // 2 200 moving points) a build costs about 270 000 instructions and a scan about 5 300 (it skips
  // the runs of 16 input points whose swept box is farther than the best distance so far; 26 000
  // without). A bin queried a few times (the safety monitor's samples over the horizon) is never
  // sorted; 0 builds on the first query. ClearanceMap uses 32: that trial's planning measured 4.42 /
  // 4.37 / 4.36 / 4.51 G instructions at 16 / 32 / 48 / 96 (5.47 G at 8 without the runs). [count]
  int scan_queries_before_build = 0;
};

// Result of a dynamic-distance query.
struct StGridHit {
  // Distance (see the contract in the file comment) [m].
  double distance_m = std::numeric_limits<double>::infinity();
  // Nearest propagated point [m]; valid only when exact == true.
  Vec3 point = Vec3::Zero();
  // True when distance_m is the exact distance (< cell size).
  bool exact = false;
  // Bin that was queried.
  int bin = 0;
};

// Logically immutable after build() (bins are filled on first use); queries are const and
// thread-safe. Not copyable (share it through a pointer, as ClearanceMap does).
class StHashGrid {
 public:
  StHashGrid() = default;
  StHashGrid(const StHashGrid&) = delete;
  StHashGrid& operator=(const StHashGrid&) = delete;
  // Build from dynamic points (positions and velocities, equal length) observed at t_start_s.
  void build(const std::vector<Vec3>& points, const std::vector<Vec3>& velocities, double t_start_s,
             const StHashGridOptions& options = {});

  // Distance from q to the nearest point at time t_s (contract in the file comment) [m].
  double distance(const Vec3& q, double t_s) const;
  // Same as distance() with the nearest point and the bin; with cap_m < c the search radius is
  // cap_m (exact below it, cap_m otherwise).
  StGridHit query(const Vec3& q, double t_s,
                  double cap_m = std::numeric_limits<double>::infinity()) const;
  // min(distance, cap_m), computed with search radius min(c, cap_m) [m].
  double distance_capped(const Vec3& q, double t_s, double cap_m) const;

  // Nearest bin index for time t_s, clamped to [0, num_bins() - 1].
  int nearest_bin(double t_s) const;
  // Time of bin k [s].
  double bin_time(int k) const { return t_start_s_ + k * options_.time_bin_s; }
  // Number of time bins K.
  int num_bins() const { return static_cast<int>(bins_.size()); }
  // Number of dynamic points (per bin).
  std::size_t num_points() const { return num_points_; }
  // True when no point was stored.
  bool empty() const { return num_points_ == 0; }
  // Build time t_start [s].
  double t_start_s() const { return t_start_s_; }
  // Largest speed among the stored points [m/s].
  double max_speed_mps() const { return max_speed_mps_; }
  // Options used at build.
  const StHashGridOptions& options() const { return options_; }
  // Number of bins that use the sparse fallback (for tests; builds every bin).
  int num_sparse_bins() const;
  // Build every bin now (otherwise each is built on its first query).
  void prepare_all_bins() const;
  // Number of bins built so far (lazy build; for tests and benchmarks).
  int num_built_bins() const;
  // Bytes held by the built bins' arrays (for benchmarks: memory per built bin).
  std::size_t built_bin_bytes() const;

 private:
  // 16 bytes of a bin's cell records (layout in the .cpp). A record holds one cell's points: their
  // quantised coordinates relative to the cell's corner, then their indices into motion_, so that a
  // query reads a cell as one run of memory.
  using Unit = detail::StGridUnit;
  // Bounding box of one cell's points in the records' quantised coordinates (exactly their min and
  // their negated max, so that one SSE2 add gives the gaps on both sides; not written for empty
  // cells), its point count and the offset of its record (in units), read together by a query.
  struct CellBox {
    std::int16_t lo[3], neg_hi[3];
    std::uint32_t count;
    std::uint32_t record;
  };
  // One time bin: points sorted by cell plus a cell lookup structure.
  struct Bin {
    // Lower corner of the cell box and its extent (dense mode).
    std::int32_t lo[3] = {0, 0, 0};
    std::int32_t n[3] = {0, 0, 0};
    // Dense mode: cell_boxes covers the n0*n1*n2 table.
    bool dense = true;
    // Sparse mode: sorted unique packed cell keys, with one cell box each.
    std::vector<std::int64_t> keys;
    // Dense mode: for every cell of the table grown by one cell on each side ((n0+2)*(n1+2)*(n2+2)
    // cells from lo - 1), which of its 3 x 3 x 3 neighbours are non-empty table cells: bit
    // 9 (ox + 1) + 3 (oy + 1) + (oz + 1) for offset (ox, oy, oz). A query finds its candidate cells
    // in one word instead of testing 27 cells for emptiness.
    std::vector<std::uint32_t> occupancy;
    // Dense mode: table index offset of the neighbour of each bit.
    std::int64_t neighbour_offset[27] = {};
    // One box per cell (dense: n0*n1*n2; sparse: one per key).
    std::vector<CellBox> cell_boxes;
    // The records, cell after cell (every unit written by the build: not zero-filled first).
    std::unique_ptr<Unit[]> records;
    std::size_t num_units = 0;
    // True when every coordinate is finite and in an unclamped cell: the quantised screen holds
    // (otherwise every point of a candidate cell gets the exact test).
    bool quantised = true;
    // Time since t_start of this bin, k * time_bin_s [s].
    double dt_s = 0.0;
  };
  // Bin k, built on first use.
  const Bin& bin(int k) const;
  // Sort the points into bin k (called once per bin).
  void build_bin(int k) const;
  // Range [begin, end) of cell indices (into cell_start) of column (x, y), z in [z0, z1] of sparse
  // bin b.
  void column_range(const Bin& b, std::int32_t x, std::int32_t y, std::int32_t z0, std::int32_t z1,
                    std::uint32_t* begin, std::uint32_t* end) const;

  StHashGridOptions options_;
  double t_start_s_ = 0.0;
  double inv_cell_ = 0.5;
  // Quantisation units per metre of the records (kQuantum * inv_cell_, see the .cpp).
  double inv_unit_ = 4096.0;
  std::size_t num_points_ = 0;
  double max_speed_mps_ = 0.0;
  // Bins, filled lazily (mutable: a query may build its bin; guarded by built_).
  mutable std::vector<Bin> bins_;
  // One flag per bin.
  std::unique_ptr<std::once_flag[]> built_;
  // Set (release) once bin k is built: a query's fast path is one acquire load, not call_once.
  std::unique_ptr<std::atomic<bool>[]> ready_;
  // Queries answered by a full scan so far, per bin (see scan_queries_before_build).
  std::unique_ptr<std::atomic<int>[]> scans_;
  // Distance query over every point (a cold bin), skipping the scan blocks whose swept box is
  // farther than the best distance so far.
  StGridHit scan_all(const Vec3& q, int k, double radius) const;
  // Observed positions and velocities, (px, py, pz, vx, vy, vz) per point.
  std::vector<double> motion_;
  // Consecutive runs of kScanBlock input points (a tracked obstacle's points arrive together, so a
  // run is compact) with the bounding boxes of their positions and of their velocities: at any
  // dt the run's positions lie in [p_lo + dt v, p_hi + dt v] per axis, a lower bound of its
  // distance to a query. `finite` is false when a value in the run is not finite (always scanned).
  struct ScanBlock {
    double p_lo[3], p_hi[3], v_lo[3], v_hi[3];
    double magnitude;  // largest |p| and |v| in the run, for the rounding margin
    std::uint32_t begin, end;
    bool finite;
  };
  static constexpr std::size_t kScanBlock = 16;
  std::vector<ScanBlock> scan_blocks_;
  // Runs of kScanGroup consecutive blocks with the union of their boxes (begin, end: block
  // indices): a group whose bound is not below the best distance so far is skipped whole, which
  // is exactly skipping each of its blocks (the union's bound is no larger than any of theirs).
  // Measured (callgrind, BM_Replay/spot, the 59 plan calls): 1 228 -> 1 148 M instructions with
  // groups of 8 (4: 1 154 M, 16: 1 163 M); the Initial call 51.89 -> 51.14 M. Caching each bin's
  // swept boxes at its first scan (tried) cost more than it saved (1 194 M): a scan's time goes to
  // the points of the blocks it cannot skip.
  static constexpr std::size_t kScanGroup = 8;
  std::vector<ScanBlock> scan_groups_;
  void build_scan_blocks();
};

}  // namespace spot
