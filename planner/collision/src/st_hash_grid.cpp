// Spatio-temporal hash grid (SPOT paper, Algorithms 1 and 2). See the header for the contract.
//
// Why this layout: Alg. 2 is called for every tree node and every edge sample, so a query must be a
// handful of array reads. Per bin the points are counting-sorted by cell in (x, y, z) order. A
// dense bin keeps, for every cell around it, a 27-bit word of its non-empty neighbour cells, so a
// query finds its candidates in one read (clipping 9 columns and testing 27 cells for emptiness
// was a third of a query's instructions). The search radius starts at the cell size (anything
// farther is reported as "at least c" anyway). The query's own cell is scanned first; its best
// distance then excludes many neighbours by q's distance to the faces (nine at a time), and the
// rest by their boxes (the earlier layout sorted all of them, up to 26 box tests and an
// insertion sort per query). A cell is one record: its points' coordinates relative to the cell's
// corner quantised to c / 8192 in 16-bit integers (x, y pairs for SSE2's multiply-add, then z),
// eight to a block, then their indices. A query computes the exact integer squared distances of
// all the cell's points (no boxes inside a cell: the float layout's chunk boxes of 8 points and
// their branches cost more than the 16-bit distances they skipped, 257 -> 206 ns CPU per random
// query with half the memory), then the exact double distance only for the points within
// quantisation resolution of the best (about 1.5 per query instead of 15 for a one-pass screen),
// all at the end of the query: the pruning uses the quantised bound of each cell's nearest point,
// so it does not wait for their (p, v) reads (BM_HashGridQuery/30: 251 ns CPU with the float
// layout, 143 ns with this one, 1 247 instead of 1 331 instructions and 9 instead of 12.6
// mispredicted branches per query in callgrind's model).
// Positions are recomputed as p + v * dt for those: per-bin SoA doubles (tried: 1 490 instead of
// 1 990 instructions per query) made the 81 bins about 14 MB instead of 6, and random queries over
// all bins got slower (945 against 683 ns CPU, loaded machine), not faster; 16-bit integers
// screen, and the one shared (p, v) array decides.
//
// Query latency, second pass (Ir per query of BM_HashGridQuery/30 in callgrind, 1 259 before;
// ns from a standalone replica of it on thread CPU time, or spot_micro's CPU medians interleaved
// with the unchanged binary on the shared 2-core machine, where +-3 ns is noise). Where the time
// goes: a random query over the 81 bins took 143 ns, the same queries in one bin 106 ns (the 5 MB
// of records come from L3, the 81 occupancy and box tables from L2), and one query repeated (hot,
// its branches learnt) 39 to 126 ns for 507 to 1 885 Ir: a query is one chain of dependent steps
// (bin, occupancy word and box, record, minimum, threshold, face gaps, neighbour boxes, their
// records, exact tests) longer than the out-of-order window, so fewer instructions off that chain
// barely show. Dropping the neighbour phase (wrong results, timing only) took 145 -> 60 ns: the
// neighbours (5.4 box tests, 1.5 visits and 0.75 scans of 76 points per query) cost more than
// the own cell (0.47 scans of 58 points); the own cell is empty for 54 % of these queries.
// Kept (every step gives the same bits; oracle and exact-scan tests, SPOT and SOGM trials equal):
//   * pass masks of 16 distances per movemask (AtMost): -52 Ir; the face gaps in SSE2 with a
//     64-entry table of excluded planes (CellGaps): -34 Ir; the own cell's box read by its index
//     and its record prefetched before the occupancy word arrives: +9 Ir, replica 157 -> 151 ns.
//     Together 1 259 -> 1 176 Ir, spot_micro 163 -> 148 and 167 -> 160 ns against the unchanged
//     163 and 167 (two interleaved rounds).
//   * the query's cell and quantised position in SSE2 lanes (MakeQuantScreen): 1 176 -> 1 165 Ir.
// Not kept (against the kept code of their time; Ir and ns of the replica unless noted):
//   * the screen distances with AVX2 where the CPU has it (a run-time choice, the same integers):
//     1 165 -> 1 116 Ir, repeated queries 89.2 -> 84.2 ns (mean of 24), random queries within
//     noise: not worth the project's only run-time CPU dispatch.
//   * prefetching the 9 rows of neighbour boxes at the start: +52 Ir, replica 147.5 -> 148.3 ns.
//   * branch-free neighbour box tests (every visit written, counted by bd2 <= t, then an
//     insertion sort): +113 Ir, 8.0 -> 6.9 mispredicts per query (callgrind's model), 142 ->
//     144 ns; with 8-byte (bd2, bit) keys sorted and expanded after: +80 Ir, -0.8 mispredicts,
//     random 142.1 -> 140.3 ns (median of 9, noise) but repeated queries 89.2 -> 93.1 ns.
//   * the own cell as one of the 27 (no own-first scan, no face gaps): 1 153 -> 1 337 Ir, 11.8
//     mispredicts, 145 -> 182 ns.
//   * QuantScreen::after with rsqrtss (a 3-cycle bound instead of sqrtsd on the threshold's chain):
//     more candidates pass (+8 Ir), no change in time.
//   * prefetching each proposed candidate's (p, v): +16 Ir, random 148.9 -> 150.1 ns (median of
//     15), repeated 89.2 -> 90.5 ns.
//   * the bin by a multiplication, the exact division checked after (off the chain's start): +11
//     Ir, random 153 -> 149 ns (median of 11, noise), repeated 85.0 -> 86.8 ns.
#include "spot/collision/st_hash_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace spot {

namespace {

// Cell coordinates are clamped to +-2^20 (2 000 km at c = 2 m) so they pack into 21 bits each.
constexpr std::int64_t kCellLimit = (std::int64_t{1} << 20) - 2;
// |x / (c / 4)| below this: the cell cannot reach the clamp (PropagatePoints' one-floor path).
constexpr double kFastSubCellLimit = 4.0 * static_cast<double>(kCellLimit - 1);
// Units of a cell edge in the records' quantised positions (see Quantise).
constexpr std::int32_t kQuantum = 8192;

// Squared distance from q to a point moving at constant velocity, dt after its observation
// (m = px, py, pz, vx, vy, vz). The one expression both the full scan and the grid's scan use, so
// that a cold bin's scan and the built bin give the same distances bit for bit.
// With SSE2 x and y share one register: the same IEEE operations in the same order (each lane
// rounds alone, then (dx^2 + dy^2) + dz^2), so the same bits as the scalar form, in 14 instead of
// 22 instructions.
inline double PointDistance2(const double* m, double dt, const double* qv) {
#ifdef __SSE2__
  const __m128d dxy = _mm_sub_pd(_mm_add_pd(_mm_loadu_pd(m), _mm_mul_pd(_mm_loadu_pd(m + 3), _mm_set1_pd(dt))),
                                 _mm_loadu_pd(qv));
  const __m128d sxy = _mm_mul_pd(dxy, dxy);
  const double dz = (m[2] + m[5] * dt) - qv[2];
  return (_mm_cvtsd_f64(sxy) + _mm_cvtsd_f64(_mm_unpackhi_pd(sxy, sxy))) + dz * dz;
#else
  const double dx = (m[0] + m[3] * dt) - qv[0];
  const double dy = (m[1] + m[4] * dt) - qv[1];
  const double dz = (m[2] + m[5] * dt) - qv[2];
  return dx * dx + dy * dy + dz * dz;
#endif
}

// std::floor without a libm-style bit manipulation (x86-64 baseline has no roundsd): truncate,
// then step down for negative non-integers. Bit-identical to std::floor for |x| < 2^52; anything
// else (huge, inf, NaN) goes to std::floor.
inline double FastFloor(double x) {
  if (!(std::abs(x) < 4503599627370496.0)) return std::floor(x);
  const double t = static_cast<double>(static_cast<std::int64_t>(x));
  return t > x ? t - 1.0 : t;
}

// std::nextafter(f, -inf) / (f, +inf) for floats by stepping the bit pattern (same result for every
// finite f; inf and NaN go to std::nextafter).
inline float NextDown(float f) {
  if (!std::isfinite(f)) return std::nextafter(f, -std::numeric_limits<float>::infinity());
  if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  u = f > 0.0f ? u - 1 : u + 1;
  std::memcpy(&f, &u, sizeof u);
  return f;
}
inline float NextUp(float f) {
  if (!std::isfinite(f)) return std::nextafter(f, std::numeric_limits<float>::infinity());
  if (f == 0.0f) return std::numeric_limits<float>::denorm_min();
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  u = f > 0.0f ? u + 1 : u - 1;
  std::memcpy(&f, &u, sizeof u);
  return f;
}

std::int32_t CellOf(double x, double inv_cell) {
  const double f = FastFloor(x * inv_cell);
  if (!(f > -static_cast<double>(kCellLimit))) return static_cast<std::int32_t>(-kCellLimit);
  if (f > static_cast<double>(kCellLimit)) return static_cast<std::int32_t>(kCellLimit);
  return static_cast<std::int32_t>(f);
}

// Lexicographic (x, y, z) key; order-preserving because each part is offset to be non-negative.
constexpr std::int64_t kKeyOffset = std::int64_t{1} << 20;
constexpr int kKeyBits = 21;
std::int64_t PackKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  return ((x + kKeyOffset) << (2 * kKeyBits)) | ((y + kKeyOffset) << kKeyBits) | (z + kKeyOffset);
}
// The z cell of a key (PackKey's last part).
inline std::int32_t KeyZ(std::int64_t key) {
  return static_cast<std::int32_t>((key & ((std::int64_t{1} << kKeyBits) - 1)) - kKeyOffset);
}

}  // namespace

void StHashGrid::build(const std::vector<Vec3>& points, const std::vector<Vec3>& velocities,
                       double t_start_s, const StHashGridOptions& options) {
  options_ = options;
  t_start_s_ = t_start_s;
  inv_cell_ = 1.0 / options_.cell_size_m;
  inv_unit_ = kQuantum * inv_cell_;
  bins_.clear();
  motion_.clear();
  max_speed_mps_ = 0.0;
  const std::size_t n = std::min(points.size(), velocities.size());
  num_points_ = n;
  const int num_bins =
      std::max(1, static_cast<int>(std::lround(options_.horizon_s / options_.time_bin_s)) + 1);
  bins_.resize(static_cast<std::size_t>(num_bins));
  built_ = std::make_unique<std::once_flag[]>(static_cast<std::size_t>(num_bins));
  ready_ = std::make_unique<std::atomic<bool>[]>(static_cast<std::size_t>(num_bins));
  for (int k = 0; k < num_bins; ++k) ready_[static_cast<std::size_t>(k)].store(false, std::memory_order_relaxed);
  scans_ = std::make_unique<std::atomic<int>[]>(static_cast<std::size_t>(num_bins));
  for (int k = 0; k < num_bins; ++k) scans_[static_cast<std::size_t>(k)].store(0, std::memory_order_relaxed);
  for (int k = 0; k < num_bins; ++k) bins_[static_cast<std::size_t>(k)].dt_s = k * options_.time_bin_s;
  if (n == 0) return;
  for (std::size_t i = 0; i < n; ++i) max_speed_mps_ = std::max(max_speed_mps_, velocities[i].norm());
  motion_.resize(6 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      motion_[6 * i + a] = points[i][a];
      motion_[6 * i + 3 + a] = velocities[i][a];
    }
  }
  build_scan_blocks();
}

void StHashGrid::build_scan_blocks() {
  scan_blocks_.clear();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t b0 = 0; b0 < num_points_; b0 += kScanBlock) {
    ScanBlock blk;
    blk.begin = static_cast<std::uint32_t>(b0);
    blk.end = static_cast<std::uint32_t>(std::min(b0 + kScanBlock, num_points_));
    blk.finite = true;
    blk.magnitude = 0.0;
    for (int a = 0; a < 3; ++a) {
      blk.p_lo[a] = blk.v_lo[a] = kInf;
      blk.p_hi[a] = blk.v_hi[a] = -kInf;
    }
    for (std::uint32_t i = blk.begin; i < blk.end; ++i) {
      const double* m = motion_.data() + 6 * static_cast<std::size_t>(i);
      for (int a = 0; a < 3; ++a) {
        blk.finite = blk.finite && std::isfinite(m[a]) && std::isfinite(m[3 + a]);
        blk.p_lo[a] = std::min(blk.p_lo[a], m[a]);
        blk.p_hi[a] = std::max(blk.p_hi[a], m[a]);
        blk.v_lo[a] = std::min(blk.v_lo[a], m[3 + a]);
        blk.v_hi[a] = std::max(blk.v_hi[a], m[3 + a]);
        blk.magnitude = std::max({blk.magnitude, std::abs(m[a]), std::abs(m[3 + a])});
      }
    }
    scan_blocks_.push_back(blk);
  }
  scan_groups_.clear();
  for (std::size_t g0 = 0; g0 < scan_blocks_.size(); g0 += kScanGroup) {
    ScanBlock grp = scan_blocks_[g0];
    grp.begin = static_cast<std::uint32_t>(g0);
    grp.end = static_cast<std::uint32_t>(std::min(g0 + kScanGroup, scan_blocks_.size()));
    for (std::uint32_t k = grp.begin + 1; k < grp.end; ++k) {
      const ScanBlock& blk = scan_blocks_[k];
      grp.finite = grp.finite && blk.finite;
      grp.magnitude = std::max(grp.magnitude, blk.magnitude);
      for (int a = 0; a < 3; ++a) {
        grp.p_lo[a] = std::min(grp.p_lo[a], blk.p_lo[a]);
        grp.p_hi[a] = std::max(grp.p_hi[a], blk.p_hi[a]);
        grp.v_lo[a] = std::min(grp.v_lo[a], blk.v_lo[a]);
        grp.v_hi[a] = std::max(grp.v_hi[a], blk.v_hi[a]);
      }
    }
    scan_groups_.push_back(grp);
  }
}

const StHashGrid::Bin& StHashGrid::bin(int k) const {
  const std::size_t i = static_cast<std::size_t>(k);
  if (!ready_[i].load(std::memory_order_acquire)) {
    std::call_once(built_[i], [this, k, i] {
      build_bin(k);
      ready_[i].store(true, std::memory_order_release);
    });
  }
  return bins_[i];
}

void StHashGrid::prepare_all_bins() const {
  for (int k = 0; k < num_bins(); ++k) {
    bin(k);
    scans_[static_cast<std::size_t>(k)].store(options_.scan_queries_before_build, std::memory_order_relaxed);
  }
}

namespace {

// Lower bound of the distance squared from q to any point of `blk` at time offset dt, as the
// computed distances see it: the swept box [p_lo + dt v_lo, p_hi + dt v_hi] (both ends of the
// velocity range, so any sign of dt) grown by a margin far above the rounding of p + v dt and of
// the distance (1e-6 m plus 1e-12 of the magnitudes; rounding is about 1e-16 of them).
inline double BlockDistance2(const double* q, double dt, const double* p_lo, const double* p_hi,
                             const double* v_lo, const double* v_hi, double magnitude) {
  const double margin = 1e-6 + 1e-12 * magnitude * (1.0 + std::abs(dt));
  double lb2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = p_lo[a] + std::min(v_lo[a] * dt, v_hi[a] * dt) - margin;
    const double hi = p_hi[a] + std::max(v_lo[a] * dt, v_hi[a] * dt) + margin;
    const double d = std::max({lo - q[a], q[a] - hi, 0.0});
    lb2 += d * d;
  }
  return lb2;
}

}  // namespace

StGridHit StHashGrid::scan_all(const Vec3& q, int k, double radius) const {
  StGridHit hit;
  hit.bin = k;
  const double dt = bins_[static_cast<std::size_t>(k)].dt_s;
  const double qv[3] = {q.x(), q.y(), q.z()};
  double best2 = radius * radius;
  std::size_t best_i = num_points_;
  // The same expressions as the grid's scan in query(), so the same distances. A skipped block
  // holds no point with a computed distance below the best so far, so the first point (in index
  // order) with the smallest distance is the one a scan of every point keeps.
  // A group is skipped only when each of its blocks would be: its box contains theirs and its
  // margin is no smaller, and the rounded bound is monotone in both, so its bound is at most
  // theirs (and best2 is the same, nothing in between being scanned).
  for (const ScanBlock& grp : scan_groups_) {
    if (grp.finite && !(BlockDistance2(qv, dt, grp.p_lo, grp.p_hi, grp.v_lo, grp.v_hi, grp.magnitude) < best2)) {
      continue;
    }
    for (std::uint32_t j = grp.begin; j < grp.end; ++j) {
      const ScanBlock& blk = scan_blocks_[j];
      if (blk.finite && !(BlockDistance2(qv, dt, blk.p_lo, blk.p_hi, blk.v_lo, blk.v_hi, blk.magnitude) < best2)) {
        continue;
      }
      const double* m = motion_.data() + 6 * static_cast<std::size_t>(blk.begin);
      for (std::size_t i = blk.begin; i < blk.end; ++i, m += 6) {
        const double d2 = PointDistance2(m, dt, qv);
        if (d2 < best2) {
          best2 = d2;
          best_i = i;
        }
      }
    }
  }
  if (best_i != num_points_) {
    const double* b = motion_.data() + 6 * best_i;
    hit.point = Vec3(b[0] + b[3] * dt, b[1] + b[4] * dt, b[2] + b[5] * dt);
    hit.distance_m = std::sqrt(best2);
    hit.exact = true;
  } else {
    hit.distance_m = radius;
  }
  return hit;
}

int StHashGrid::num_built_bins() const {
  int c = 0;
  for (const Bin& b : bins_) c += b.cell_boxes.empty() ? 0 : 1;
  return c;
}

std::size_t StHashGrid::built_bin_bytes() const {
  std::size_t bytes = 0;
  for (const Bin& b : bins_) {
    bytes += b.num_units * sizeof(Unit) + b.cell_boxes.capacity() * sizeof(CellBox) +
             b.keys.capacity() * sizeof(std::int64_t) + b.occupancy.capacity() * sizeof(std::uint32_t);
  }
  return bytes;
}

namespace {

// Positions p + v dt of the n points of motion (6 doubles each) into prop, their cells into cell
// and their 6-bit Morton code of the c / 4 sub-cells inside the cell into morton; lo and hi
// receive the inclusive cell extent per axis. Returns whether every coordinate is finite and in an
// unclamped cell (then the quantised positions hold, see Quantise).
inline bool PropagatePoints(const double* motion, std::size_t n, double dt, double inv_cell,
                            double* prop, std::int32_t* cell, std::uint8_t* morton,
                            std::int32_t* lo_out, std::int32_t* hi_out) {
  const double sub_inv = 4.0 * inv_cell;  // Morton sub-cells of c / 4 inside a cell
  std::int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX};
  std::int32_t hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
  bool unclamped = true;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t m = 0;
    for (int a = 0; a < 3; ++a) {
      const double x = motion[6 * i + a] + motion[6 * i + 3 + a] * dt;
      prop[3 * i + a] = x;
      // One floor for the cell and its sub-cell: x * sub_inv is exactly 4 (x * inv_cell) (a power
      // of two scaling), so floor(x * sub_inv) >> 2 == floor(x * inv_cell) == CellOf(x) and the
      // low two bits are the sub-cell, wherever CellOf does not clamp (everything but 2 000 km out).
      const double y4 = x * sub_inv;
      std::int32_t c;
      int sub;
      if (std::abs(y4) < kFastSubCellLimit) {
        std::int64_t f = static_cast<std::int64_t>(y4);
        f -= static_cast<double>(f) > y4 ? 1 : 0;
        c = static_cast<std::int32_t>(f >> 2);  // arithmetic shift: floor division by 4
        sub = static_cast<int>(f & 3);
      } else {
        unclamped = false;
        c = CellOf(x, inv_cell);
        sub = std::clamp(static_cast<int>(std::clamp(FastFloor(y4), -4.0 * kCellLimit, 4.0 * kCellLimit)) - 4 * c, 0, 3);
      }
      cell[3 * i + a] = c;
      lo[a] = std::min(lo[a], c);
      hi[a] = std::max(hi[a], c);
      m = static_cast<std::uint8_t>(m | ((sub & 1) << a) | ((sub >> 1) << (a + 3)));
    }
    morton[i] = m;
  }
  for (int a = 0; a < 3; ++a) {
    lo_out[a] = lo[a];
    hi_out[a] = hi[a];
  }
  return unclamped;
}

// Dense bins: a stable counting sort of the points by their index in the lo/ext cell table:
// order[] = point indices sorted by cell, point_start[] = per-cell offsets into order.
void SortByDenseCell(const std::vector<std::int32_t>& cell, std::size_t n, const std::int32_t* lo,
                     const std::int64_t* ext, std::vector<std::uint32_t>* slot,
                     std::vector<std::uint32_t>* point_start, std::vector<std::uint32_t>* order) {
  const std::int64_t cells = ext[0] * ext[1] * ext[2];
  point_start->assign(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t idx = ((std::int64_t{cell[3 * i]} - lo[0]) * ext[1] +
                              (cell[3 * i + 1] - lo[1])) * ext[2] + (cell[3 * i + 2] - lo[2]);
    (*slot)[i] = static_cast<std::uint32_t>(idx);
    ++(*point_start)[static_cast<std::size_t>(idx) + 1];
  }
  std::partial_sum(point_start->begin(), point_start->end(), point_start->begin());
  std::vector<std::uint32_t> fill(point_start->begin(), point_start->end() - 1);
  for (std::size_t i = 0; i < n; ++i) (*order)[fill[(*slot)[i]]++] = static_cast<std::uint32_t>(i);
}

// Sparse bins: points sorted by (packed cell key, index); keys[] = the distinct cell keys,
// point_start[] = per-key offsets into order.
void SortBySparseKey(const std::vector<std::int32_t>& cell, std::size_t n,
                     std::vector<std::int64_t>* keys, std::vector<std::uint32_t>* point_start,
                     std::vector<std::uint32_t>* order) {
  std::vector<std::pair<std::int64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    keyed[i] = {PackKey(cell[3 * i], cell[3 * i + 1], cell[3 * i + 2]), static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  keys->clear();
  point_start->clear();
  for (std::size_t j = 0; j < n; ++j) {
    if (j == 0 || keyed[j].first != keyed[j - 1].first) {
      keys->push_back(keyed[j].first);
      point_start->push_back(static_cast<std::uint32_t>(j));
    }
    (*order)[j] = keyed[j].second;
  }
  point_start->push_back(static_cast<std::uint32_t>(n));
}

// Order one cell's points order[a0, a1) by (Morton code, index): a cell's points arrive in
// ascending index order (the dense path is a stable counting sort, the sparse path sorts
// (key, index) pairs), so a stable counting sort on the 6-bit code gives exactly that order.
void MortonSortCell(const std::uint8_t* morton, std::uint32_t a0, std::uint32_t a1,
                    std::uint32_t* scratch, std::uint32_t* order) {
  std::uint32_t count[65] = {};
  for (std::uint32_t j = a0; j < a1; ++j) ++count[morton[order[j]] + 1];
  for (int m = 0; m < 64; ++m) count[m + 1] += count[m];
  for (std::uint32_t j = a0; j < a1; ++j) scratch[count[morton[order[j]]]++] = order[j];
  std::copy(scratch, scratch + (a1 - a0), order + a0);
}

// Fills b->occupancy and b->neighbour_offset (see the Bin comment) from b->n and b->cell_boxes:
// every non-empty cell sets its bit in the 27 grown cells around it, so the cost follows the
// table, not 27 times it. The bits are in (ox, oy, oz) lexicographic order, which is the table
// order of the neighbours (the row-major index is lexicographic in (x, y, z)).
template <class BinT>
void BuildOccupancy(BinT* b) {
  const std::int64_t n0 = b->n[0], n1 = b->n[1], n2 = b->n[2];
  const std::int64_t g1 = n1 + 2, g2 = n2 + 2;
  b->occupancy.assign(static_cast<std::size_t>((n0 + 2) * g1 * g2), 0);
  for (int bit = 0; bit < 27; ++bit) b->neighbour_offset[bit] = (bit / 9 - 1) * n1 * n2 + (bit / 3 % 3 - 1) * n2 + (bit % 3 - 1);
  for (std::int64_t cell = 0; cell < n0 * n1 * n2; ++cell) {
    if (b->cell_boxes[static_cast<std::size_t>(cell)].count == 0) continue;
    const std::int64_t iz = cell % n2, iy = (cell / n2) % n1, ix = cell / (n2 * n1);
    // The grown cell (x, y, z) sees this cell (grown (ix + 1, iy + 1, iz + 1)) at offset
    // (ix + 1 - x, iy + 1 - y, iz + 1 - z).
    for (std::int64_t x = ix; x <= ix + 2; ++x) {
      for (std::int64_t y = iy; y <= iy + 2; ++y) {
        for (std::int64_t z = iz; z <= iz + 2; ++z) {
          const int bit = static_cast<int>(9 * (ix + 2 - x) + 3 * (iy + 2 - y) + (iz + 2 - z));
          b->occupancy[static_cast<std::size_t>((x * g1 + y) * g2 + z)] |= 1u << bit;
        }
      }
    }
  }
}

// Quantised positions: a point's coordinate relative to its cell's lower corner k c, in units of
// c / kQuantum (scaled by the grid's inv_unit_ = kQuantum / c), rounded to the nearest unit and
// clamped to [0, kQuantum]. A point lies within 2^-51 |k c| of its cell, so the quantised value is
// within 0.5 + 2^-18 units of the exact one wherever no cell is clamped (|k| < 2^20); see
// QuantScreen for the bound a query builds on it.
inline std::int16_t Quantise(double x, double corner, double inv_unit) {
  const double r = (x - corner) * inv_unit;
  const double clamped = r > 0.0 ? (r < kQuantum ? r : kQuantum) : 0.0;  // NaN: 0
  return static_cast<std::int16_t>(static_cast<std::int32_t>(clamped + 0.5));
}

// A cell's record, in 16-byte units from its box's offset (ScanCell reads it):
//   per block of 8 points (the last one padded), 3 units of int16: x0 y0 x1 y1 x2 y2 x3 y3, then
//           x4 y4 .. x7 y7, then z0 .. z7 (quantised; padding lanes kPadXY, kPadXY, kPadZ: masked
//           by the count, and farther than any threshold from every query so that they are
//           never the minimum of a block that has a candidate, with no 32-bit overflow)
//   then the points' indices into motion_, four to a unit (the last unit padded with 0).
constexpr std::int16_t kPadXY = 22800, kPadZ = 4096;
constexpr std::uint32_t NumBlocks(std::uint32_t count) { return (count + 7) / 8; }
constexpr std::uint32_t RecordUnits(std::uint32_t count) { return 3 * NumBlocks(count) + (count + 3) / 4; }

// The cell box and the record (layout above) of the points order[0, count) of cell `cell`, in one
// pass. Box and Unit are the grid's types.
template <class Box, class Unit>
void WriteCell(const double* prop, const std::uint32_t* order, std::uint32_t count, const std::int32_t* cell,
               double c, double inv_unit, Box* box, Unit* r) {
  const double corner[3] = {cell[0] * c, cell[1] * c, cell[2] * c};
  for (int a = 0; a < 3; ++a) {
    box->lo[a] = kQuantum;
    box->neg_hi[a] = 0;
  }
  for (std::uint32_t b = 0; b < NumBlocks(count); ++b) {
    std::int16_t block[24];  // the block's three units
    for (std::uint32_t j = 0; j < 8; ++j) {
      std::int16_t v[3] = {kPadXY, kPadXY, kPadZ};
      if (8 * b + j < count) {
        const double* p = prop + 3 * static_cast<std::size_t>(order[8 * b + j]);
        for (int a = 0; a < 3; ++a) {
          v[a] = Quantise(p[a], corner[a], inv_unit);
          box->lo[a] = std::min(box->lo[a], v[a]);
          box->neg_hi[a] = std::min(box->neg_hi[a], static_cast<std::int16_t>(-v[a]));
        }
      }
      block[2 * j] = v[0];
      block[2 * j + 1] = v[1];
      block[16 + j] = v[2];
    }
    std::memcpy(r + 3 * b, block, sizeof block);
  }
  Unit* indices = r + 3 * NumBlocks(count);
  for (std::uint32_t j = 0; j < 4 * ((count + 3) / 4); ++j) indices[j / 4].u[j % 4] = j < count ? order[j] : 0;
}

// Per-thread scratch of build_bin; reserve() only grows the buffers.
struct BuildScratch {
  std::vector<double> prop;
  std::vector<std::int32_t> cell;
  std::vector<std::uint8_t> morton;
  std::vector<std::uint32_t> slot, point_start, scratch, order;
  void reserve(std::size_t n) {
    if (order.size() >= n) return;
    prop.resize(3 * n);
    cell.resize(3 * n);
    morton.resize(n);
    slot.resize(n);
    scratch.resize(n);
    order.resize(n);
  }
};

// The query's scan order of a sparse bin's 3 x 3 columns (x offset, then y offset).
constexpr int kScanOrder[3] = {0, -1, 1};

}  // namespace

void StHashGrid::build_bin(int k) const {
  Bin& b = bins_[static_cast<std::size_t>(k)];
  const std::size_t n = num_points_;
  if (n == 0) return;
  // Scratch of this thread, reused by every bin build: zero-filling fresh vectors was a fifth of
  // a build (every element below is written before it is read).
  thread_local BuildScratch work;
  work.reserve(n);
  std::vector<double>& prop = work.prop;
  std::vector<std::int32_t>& cell = work.cell;
  std::vector<std::uint8_t>& morton = work.morton;
  std::vector<std::uint32_t>& slot = work.slot;
  std::vector<std::uint32_t>& point_start = work.point_start;
  std::vector<std::uint32_t>& scratch = work.scratch;
  std::vector<std::uint32_t>& order = work.order;
  std::int32_t lo[3], hi[3];
  b.quantised = PropagatePoints(motion_.data(), n, b.dt_s, inv_cell_, prop.data(), cell.data(), morton.data(), lo, hi);
  std::int64_t ext[3];
  for (int a = 0; a < 3; ++a) ext[a] = std::int64_t{hi[a]} - lo[a] + 1;
  const std::int64_t grown_cells = (ext[0] + 2) * (ext[1] + 2) * (ext[2] + 2);
  b.dense = grown_cells <= options_.max_dense_cells_per_bin;
  // 1. order[] = point indices sorted by cell; point_start[] = per-cell offsets into order.
  if (b.dense) {
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = lo[a];
      b.n[a] = static_cast<std::int32_t>(ext[a]);
    }
    SortByDenseCell(cell, n, lo, ext, &slot, &point_start, &order);
  } else {
    SortBySparseKey(cell, n, &b.keys, &point_start, &order);
  }
  // 2. Inside each cell: Morton order, then its box and record.
  const std::size_t num_cells = point_start.size() - 1;
  b.cell_boxes.resize(num_cells);
  std::uint32_t units = 0;  // exactly, so that the array holds no slack
  for (std::size_t c = 0; c < num_cells; ++c) {
    const std::uint32_t count = point_start[c + 1] - point_start[c];
    b.cell_boxes[c].count = count;
    b.cell_boxes[c].record = units;
    units += count == 0 ? 0 : RecordUnits(count);
  }
  b.records.reset(new Unit[units]);  // default-initialised: WriteCell writes every unit
  b.num_units = units;
  for (std::size_t c = 0; c < num_cells; ++c) {
    const std::uint32_t a0 = point_start[c], a1 = point_start[c + 1];
    if (a1 - a0 > 1) MortonSortCell(morton.data(), a0, a1, scratch.data(), order.data());
    if (a1 > a0) {
      WriteCell(prop.data(), order.data() + a0, a1 - a0, cell.data() + 3 * static_cast<std::size_t>(order[a0]),
                options_.cell_size_m, inv_unit_, &b.cell_boxes[c], b.records.get() + b.cell_boxes[c].record);
    }
  }
  if (b.dense) BuildOccupancy(&b);
}

int StHashGrid::nearest_bin(double t_s) const {
  const int last = static_cast<int>(bins_.size()) - 1;
  const double x = (t_s - t_start_s_) / options_.time_bin_s;
  if (!(x > 0.0)) return 0;  // also NaN
  if (x >= last) return std::max(last, 0);
  return std::min(last, static_cast<int>(x + 0.5));  // x + 0.5 > 0: truncation is the floor
}

int StHashGrid::num_sparse_bins() const {
  prepare_all_bins();
  int c = 0;
  for (const Bin& b : bins_) c += b.dense ? 0 : 1;
  return c;
}

namespace {

// Squared distance from q to a float box (0 inside; +inf for an empty box). A lower bound of the
// squared distance of every point inside as PointDistance2 computes it: rounding is monotone, so
// lo <= p gives fl(lo - q) <= fl(p - q), and so on through the squares and the sum; pruning with it
// never skips a point that would have won. x and y go through one SSE2 register pair (the x86-64
// baseline); the scalar loop compiled to branches and float conversions, ~40 instructions.
inline double BoxDistance2(const float* lo, const float* hi, const double* q) {
#ifdef __SSE2__
  const __m128d qxy = _mm_loadu_pd(q);
  const __m128d lxy = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(lo))));
  const __m128d hxy = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(hi))));
  const __m128d gxy = _mm_max_pd(_mm_max_pd(_mm_sub_pd(lxy, qxy), _mm_sub_pd(qxy, hxy)), _mm_setzero_pd());
  const __m128d sxy = _mm_mul_pd(gxy, gxy);
  const double gz = std::max(std::max(static_cast<double>(lo[2]) - q[2], q[2] - static_cast<double>(hi[2])), 0.0);
  return (_mm_cvtsd_f64(sxy) + _mm_cvtsd_f64(_mm_unpackhi_pd(sxy, sxy))) + gz * gz;
#else
  double lb2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double below = static_cast<double>(lo[a]) - q[a];
    const double above = q[a] - static_cast<double>(hi[a]);
    const double g = std::max(std::max(below, above), 0.0);
    lb2 += g * g;
  }
  return lb2;
#endif
}

// The quantised screen of one query: the query relative to its cell's lower corner, quantised like
// the points, and the integer threshold t(best2) = floor(k1 * best2 + k0) that the quantised
// squared distance (dx^2 + dy^2) + dz^2 (exact in 32-bit integers) of every point whose exact
// squared distance (double, PointDistance2) is at most best2 does not exceed. So screening never
// drops a point that could win or tie, and the exact test of the survivors keeps the hits bit for bit.
//
// Why that bound (w = inv_unit_ = kQuantum / c as computed, units of 1 / w): a point of the
// neighbour at offset o is quantised relative to its own corner, so against the query it is
// compared with q's value minus kQuantum o, which is within 2^-40 of the exact shift c w. Each
// quantised coordinate is within 0.5 + 2^-18 units of the exact one (Quantise), so per axis the
// quantised difference is within E = 1 + 2^-16 units of w (p - q), where p is the double position
// the exact test uses (the bin build's p + v dt). The exact d2 <= best2 means |p - q|^2 <= best2
// (1 + 1e-15) (the double rounding), and the quantised distance is within sqrt(3) E of w |p - q|,
// so its square is at most w^2 best2 (1 + 1e-15) + 2 sqrt(3) E w |radius| + 3 E^2 (best2 never
// exceeds radius^2). The threshold takes a factor 1 + 1e-9 (the rounding of w^2, of k0 and of the
// threshold itself) and adds 1. A query whose cell is clamped is farther than the radius from
// every point of a bin without clamped cells (and a NaN query matches nothing), so the screen
// only has to hold in unclamped cells. Bins with clamped cells or non-finite coordinates turn
// the screen off (t = INT32_MAX: every point passes and nothing is pruned, since no quantised
// distance or bound exceeds 3 * (2 kQuantum)^2).
struct QuantScreen {
  static constexpr double kE = 1.0 + 0x1p-16;
  std::int32_t q[3];  // in [0, kQuantum]
  double k0, k1, inv_w2;
  // Threshold for the best squared distance so far.
  std::int32_t threshold(double best2) const {
    const double t = k1 * best2 + k0;
    return t < 2147483647.0 ? static_cast<std::int32_t>(t) : INT32_MAX;  // NaN too: screen off
  }
  // Bound of the threshold once a point at quantised squared distance m (a float at most 2^-24
  // below the integer) is offered: its exact squared distance is at most
  // ((sqrt(m (1 + 2^-23)) + sqrt(3) E) / w)^2 (1 + 1e-15).
  std::int32_t after(float m) const {
    const double r = std::sqrt(static_cast<double>(m) * (1.0 + 0x1p-23)) + 1.7320508075688773 * kE;
    return threshold(r * r * inv_w2);
  }
};

// The screen of query qv, with its cell (CellOf) into cell. inv_unit = kQuantum * inv_cell exactly
// (a power of two scaling), so floor(qv * inv_unit) >> 13 is floor(qv * inv_cell), the cell, and
// its low bits with the fraction are the quantised position (within 0.5 + 2^-18 units, as
// Quantise: the product rounds to 2^-53 of at most 2^33 units) wherever no cell is clamped.
inline QuantScreen MakeQuantScreen(const double* qv, double c, double inv_cell, double inv_unit, double radius,
                                   bool on, std::int32_t* cell) {
  static_assert(kQuantum == 1 << 13, "the cell is the quantised position >> 13");
  QuantScreen s;
#ifdef __SSE2__
  // Below 2^31 units (524 km at c = 2 m) the loop's steps in 32-bit lanes, x and y together: the
  // same truncation, floor step, shift and rounding, so the same cell and q (BM_HashGridQuery/30
  // 1 176 -> 1 165 Ir per query).
  const __m128d scale = _mm_set1_pd(inv_unit);
  const __m128d yxy = _mm_mul_pd(_mm_loadu_pd(qv), scale), yz = _mm_mul_pd(_mm_set1_pd(qv[2]), scale);
  const __m128d sign = _mm_set1_pd(-0.0), limit = _mm_set1_pd(2147483648.0);
  if ((_mm_movemask_pd(_mm_cmplt_pd(_mm_andnot_pd(sign, yxy), limit)) &
       _mm_movemask_pd(_mm_cmplt_pd(_mm_andnot_pd(sign, yz), limit))) == 3) {  // NaN: the loop
    const auto floor_quant = [](__m128d y, __m128i* cell_out, __m128i* q_out) {
      const __m128i t = _mm_cvttpd_epi32(y);  // truncation, lanes 0 and 1
      const __m128i above = _mm_shuffle_epi32(_mm_castpd_si128(_mm_cmpgt_pd(_mm_cvtepi32_pd(t), y)), _MM_SHUFFLE(3, 3, 2, 0));
      const __m128i ce = _mm_srai_epi32(_mm_add_epi32(t, above), 13);  // floor, then floor division
      *cell_out = ce;
      *q_out = _mm_cvttpd_epi32(_mm_add_pd(_mm_sub_pd(y, _mm_mul_pd(_mm_set1_pd(kQuantum), _mm_cvtepi32_pd(ce))), _mm_set1_pd(0.5)));
    };
    __m128i cxy, qxy, cz, qz;
    floor_quant(yxy, &cxy, &qxy);
    floor_quant(yz, &cz, &qz);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(cell), cxy);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(s.q), qxy);
    cell[2] = _mm_cvtsi128_si32(cz);
    s.q[2] = _mm_cvtsi128_si32(qz);
  } else
#endif
  for (int a = 0; a < 3; ++a) {
    const double y = qv[a] * inv_unit;
    if (std::abs(y) < kQuantum * static_cast<double>(kCellLimit - 1)) {
      std::int64_t f = static_cast<std::int64_t>(y);
      f -= static_cast<double>(f) > y ? 1 : 0;
      cell[a] = static_cast<std::int32_t>(f >> 13);  // arithmetic shift: floor division
      s.q[a] = static_cast<std::int32_t>(y - kQuantum * static_cast<double>(cell[a]) + 0.5);
    } else {
      cell[a] = CellOf(qv[a], inv_cell);
      s.q[a] = Quantise(qv[a], cell[a] * c, inv_unit);
    }
  }
  s.inv_w2 = (1.0 + 1e-9) / (inv_unit * inv_unit);
  s.k1 = on ? inv_unit * inv_unit * (1.0 + 1e-9) : 0.0;
  s.k0 = on ? (2.0 * 1.7320508075688773 * QuantScreen::kE * std::abs(radius) * inv_unit + 3.0 * QuantScreen::kE * QuantScreen::kE) * (1.0 + 1e-9) + 1.0
            : std::numeric_limits<double>::infinity();
  return s;
}

// A cell as a scan sees it: its record, point count and position in the candidate list (dense
// bins: its neighbour bit, which orders the neighbours as the table does; sparse bins: the order
// of the column scan).
struct CellRef {
  const detail::StGridUnit* record;
  std::uint32_t count, pos;
};

// The index of point j of a record (layout above).
inline std::uint32_t RecordIndex(const CellRef& cell, std::uint32_t j) {
  return cell.record[3 * NumBlocks(cell.count) + j / 4].u[j % 4];
}

// The box bound of the earlier layout for a cell (its box of p + v dt, rounded outward to floats,
// then BoxDistance2), recomputed from the record's indices: only exact ties need it.
inline double EarlierCellBound(const CellRef& cell, const double* motion, double dt, const double* qv) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  double mn[3] = {kInf, kInf, kInf}, mx[3] = {-kInf, -kInf, -kInf};
  for (std::uint32_t j = 0; j < cell.count; ++j) {
    const double* m = motion + 6 * static_cast<std::size_t>(RecordIndex(cell, j));
    for (int a = 0; a < 3; ++a) {
      const double x = m[a] + m[3 + a] * dt;  // the bin build's expression, so the same bits
      mn[a] = std::min(mn[a], x);
      mx[a] = std::max(mx[a], x);
    }
  }
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = mn[a] == kInf ? kInfF : NextDown(static_cast<float>(mn[a]));
    hi[a] = mx[a] == -kInf ? -kInfF : NextUp(static_cast<float>(mx[a]));
  }
  return BoxDistance2(lo, hi, qv);
}

// The nearest point so far, with the order that breaks exact ties as the sequential scan of the
// earlier layout did: it visited the cells by (box bound lb2, position in the candidate list) and
// the points of a cell in their stored order, keeping the first point with the smallest distance.
// So the winner is the smallest (d2, lb2, pos, slot), which no visit order changes: the query may
// visit its own cell first, sort by other bounds and skip cells, provided no pruning drops a point
// with d2 <= best2 (every bound below prunes only what lies strictly beyond best2). lb2 is only
// needed for equal distances from different cells, so it is recomputed then.
struct Nearest {
  double best2;
  std::uint32_t best_i = UINT32_MAX;  // UINT32_MAX: none yet (then only d2 < best2 = radius^2 counts)
  CellRef cell{};                     // the winner's cell and slot
  std::uint32_t slot = 0;
  std::int32_t t;  // screen threshold of best2
  QuantScreen screen;
  const double* motion;
  double dt;
  const double* qv;

  // Candidates whose exact test is pending (offered together, so that the scan does not wait for
  // the (p, v) reads): at most kPending, with their quantised squared distances.
  static constexpr int kPending = 16;
  struct Candidate {
    CellRef cell;
    std::uint32_t slot;
    std::int32_t d2;
  };
  Candidate pending[kPending];
  int num_pending = 0;
  void propose(const CellRef& c, std::uint32_t cell_slot, std::int32_t d2) {
    if (num_pending == kPending) flush();
    pending[num_pending++] = Candidate{c, cell_slot, d2};
  }
  // Offers the pending candidates still within the threshold.
  void flush() {
    for (int j = 0; j < num_pending; ++j) {
      if (pending[j].d2 <= t) offer(pending[j].cell, pending[j].slot);
    }
    num_pending = 0;
  }
  // Offers point `slot` of cell.
  void offer(const CellRef& c, std::uint32_t cell_slot) {
    const std::uint32_t i = RecordIndex(c, cell_slot);
    const double d2 = PointDistance2(motion + 6 * static_cast<std::size_t>(i), dt, qv);
    if (d2 < best2 || (d2 == best2 && best_i != UINT32_MAX && before(c, cell_slot))) {
      best2 = d2;
      best_i = i;
      cell = c;
      slot = cell_slot;
      t = std::min(t, screen.threshold(best2));
    }
  }
  bool before(const CellRef& c, std::uint32_t cell_slot) const {
    if (c.record == cell.record) return cell_slot < slot;
    const double lb2 = EarlierCellBound(c, motion, dt, qv), best_lb2 = EarlierCellBound(cell, motion, dt, qv);
    if (lb2 != best_lb2) return lb2 < best_lb2;
    return c.pos < cell.pos;
  }
};

// A cell to scan, with its box bound and the query's quantised position against its corner.
struct CellVisit {
  std::int32_t bd2;
  std::int32_t qn[3];
  CellRef cell;
};

// Inserts a visit, keeping visits sorted by bound.
inline void InsertVisit(const CellVisit& visit, CellVisit* visits, int* num_visits) {
  int j = (*num_visits)++;
  while (j > 0 && visits[j - 1].bd2 > visit.bd2) {
    visits[j] = visits[j - 1];
    --j;
  }
  visits[j] = visit;
}

// kQuantum (ox, oy, oz, -ox, -oy, -oz, 0, 0) for neighbour bit 9 (ox + 1) + 3 (oy + 1) + (oz + 1).
struct alignas(16) BoxShift {
  std::int16_t v[8];
};
constexpr std::array<BoxShift, 27> MakeBoxShifts() {
  std::array<BoxShift, 27> table{};
  for (int bit = 0; bit < 27; ++bit) {
    const int o[3] = {bit / 9 - 1, bit / 3 % 3 - 1, bit % 3 - 1};
    for (int a = 0; a < 3; ++a) {
      table[bit].v[a] = static_cast<std::int16_t>(o[a] * kQuantum);
      table[bit].v[3 + a] = static_cast<std::int16_t>(-o[a] * kQuantum);
    }
  }
  return table;
}
constexpr std::array<BoxShift, 27> kBoxShift = MakeBoxShifts();

// The query against a cell's corner as the box test reads it: -qn[0..2], qn[0..2], 0, 0 (int16),
// for the own cell (Own) and shifted to the neighbour of each bit (the neighbour at offset o sees
// qn = q - kQuantum o).
struct alignas(16) BoxQuery {
  std::int16_t v[8];
  static BoxQuery Own(const std::int32_t* q) {
    BoxQuery bq;
#ifdef __SSE2__  // one 16-byte store, so that the loads of the box tests forward from it
    _mm_store_si128(reinterpret_cast<__m128i*>(bq.v),
                    _mm_setr_epi16(static_cast<short>(-q[0]), static_cast<short>(-q[1]), static_cast<short>(-q[2]),
                                   static_cast<short>(q[0]), static_cast<short>(q[1]), static_cast<short>(q[2]), 0, 0));
#else
    for (int a = 0; a < 3; ++a) {
      bq.v[a] = static_cast<std::int16_t>(-q[a]);
      bq.v[3 + a] = static_cast<std::int16_t>(q[a]);
    }
    bq.v[6] = bq.v[7] = 0;
#endif
    return bq;
  }
  BoxQuery shifted(unsigned bit) const {
    BoxQuery bq;
#ifdef __SSE2__
    _mm_store_si128(reinterpret_cast<__m128i*>(bq.v), _mm_add_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(v)),
                                                                     _mm_load_si128(reinterpret_cast<const __m128i*>(kBoxShift[bit].v))));
#else
    for (int j = 0; j < 8; ++j) bq.v[j] = static_cast<std::int16_t>(v[j] + kBoxShift[bit].v[j]);
#endif
    return bq;
  }
};

// Squared quantised gaps from the query to the faces of its cell, for the neighbours at offset -1
// and +1 on each axis. A point of the neighbour at offset -1 is compared with q + kQuantum and its
// own coordinate is at most kQuantum, so its quantised difference is at least q (kQuantum - q for
// +1, whose points are at least 0 against q - kQuantum): a face's gap is a lower bound of the
// quantised squared distance of every point of the 9 neighbours on that side, exactly (integers,
// no rounding). The sums over a neighbour's
// offsets (edges, corners) are not tested: its box test, which reads the box the scan needs
// anyway, is never weaker, and the extra branch per neighbour cost more than it saved
// (BM_HashGridQuery/30 about 160 -> 150 ns).
// With SSE2 the six gaps are two multiply-adds of the box query's lanes and one compare each, and
// their 6-bit mask indexes a table of the excluded planes (the scalar loop of 12 compares and
// selects: 34 Ir per query more).
constexpr unsigned kPlaneX = 0x1FFu, kPlaneY = 0x7u | 0x7u << 9 | 0x7u << 18, kPlaneZ = 0x1249249u;
// Bit j of the index: j = 0, 1, 2 the upper face of axis j is beyond t, j = 3, 4, 5 the lower one.
constexpr std::array<unsigned, 64> MakeExcludedPlanes() {
  std::array<unsigned, 64> table{};
  constexpr unsigned kBelow[3] = {kPlaneX, kPlaneY, kPlaneZ};
  constexpr unsigned kAbove[3] = {kPlaneX << 18, kPlaneY << 6, kPlaneZ << 2};
  for (unsigned idx = 0; idx < 64; ++idx) {
    for (int a = 0; a < 3; ++a) {
      table[idx] |= (idx >> a & 1u) != 0 ? kAbove[a] : 0u;
      table[idx] |= (idx >> (3 + a) & 1u) != 0 ? kBelow[a] : 0u;
    }
  }
  return table;
}
constexpr std::array<unsigned, 64> kExcludedPlanes = MakeExcludedPlanes();
struct CellGaps {
#ifdef __SSE2__
  __m128i above_below0, below12;  // (kQuantum - q_a)^2 for a = 0, 1, 2, q_0^2; q_1^2, q_2^2, 0, 0
  explicit CellGaps(const BoxQuery& own) {
    // own lanes: -q, q, 0, 0; plus (kQuantum, kQuantum, kQuantum, 0 ..): kQuantum - q, q, 0, 0
    // (each in [0, kQuantum], so the 16-bit lanes and the 32-bit squares are exact).
    const __m128i x = _mm_add_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(own.v)),
                                    _mm_setr_epi16(kQuantum, kQuantum, kQuantum, 0, 0, 0, 0, 0));
    const __m128i lo = _mm_unpacklo_epi16(x, _mm_setzero_si128()), hi = _mm_unpackhi_epi16(x, _mm_setzero_si128());
    above_below0 = _mm_madd_epi16(lo, lo);
    below12 = _mm_madd_epi16(hi, hi);
  }
  // The neighbour bits that a face gap above t excludes (all of the plane o_a = -1 or +1).
  unsigned excluded(std::int32_t t) const {
    const __m128i tt = _mm_set1_epi32(t);
    const int idx = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(above_below0, tt))) |
                    _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(below12, tt))) << 4;
    return kExcludedPlanes[static_cast<std::size_t>(idx)];
  }
#else
  std::int32_t below[3], above[3];  // squared gaps to the lower and the upper face per axis
  explicit CellGaps(const BoxQuery& own) {
    for (int a = 0; a < 3; ++a) {
      below[a] = own.v[3 + a] * own.v[3 + a];
      above[a] = (kQuantum - own.v[3 + a]) * (kQuantum - own.v[3 + a]);
    }
  }
  unsigned excluded(std::int32_t t) const {
    unsigned idx = 0;
    for (int a = 0; a < 3; ++a) {
      idx |= above[a] > t ? 1u << a : 0u;
      idx |= below[a] > t ? 1u << (3 + a) : 0u;
    }
    return kExcludedPlanes[idx];
  }
#endif
};

// Quantised squared distance from the query (bq) to a cell box: never above any of its points'
// (their quantised coordinates lie in the box), so a box beyond the screen threshold holds no
// candidate. Exact: lo - qn and qn - hi lie in [-2^14, 2^14], one of them at most 0 per axis.
// Box is the grid's cell box type (lo, then -hi, as int16).
template <class Box>
inline std::int32_t CellBoxDistance2(const Box& box, const BoxQuery& bq) {
  static_assert(sizeof(Box) >= 16 && offsetof(Box, neg_hi) == 6, "lo and -hi in the first 12 bytes");
#ifdef __SSE2__
  const __m128i gaps = _mm_max_epi16(_mm_add_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(&box)),
                                                   _mm_load_si128(reinterpret_cast<const __m128i*>(bq.v))),
                                     _mm_setzero_si128());  // lo - qn, qn - hi (lanes 0-5), at least 0
  const __m128i g = _mm_and_si128(_mm_add_epi16(gaps, _mm_srli_si128(gaps, 6)), _mm_setr_epi16(-1, -1, -1, 0, 0, 0, 0, 0));
  const __m128i g2 = _mm_madd_epi16(g, g);  // gx^2 + gy^2, gz^2, 0, 0
  return _mm_cvtsi128_si32(_mm_add_epi32(g2, _mm_shuffle_epi32(g2, _MM_SHUFFLE(1, 1, 1, 1))));
#else
  std::int32_t d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const std::int32_t g = std::max(box.lo[a] + bq.v[a], 0) + std::max(box.neg_hi[a] + bq.v[3 + a], 0);
    d2 += g * g;
  }
  return d2;
#endif
}

// The hit from the best point found (best_i, at squared distance best2), or "at least radius"
// when none was closer (best_i == UINT32_MAX).
inline void SetNearest(const double* motion, double dt, std::uint32_t best_i, double best2,
                       double radius, StGridHit* hit) {
  if (best_i != UINT32_MAX) {
    const double* m = motion + 6 * static_cast<std::size_t>(best_i);
    hit->point = Vec3(m[0] + m[3] * dt, m[1] + m[4] * dt, m[2] + m[5] * dt);
    hit->distance_m = std::sqrt(best2);
    hit->exact = true;
  } else {
    hit->distance_m = radius;
  }
}

// Index of the lowest set bit of a non-zero mask.
inline unsigned LowestBit(std::uint64_t mask) {
#if defined(__GNUC__)
  return static_cast<unsigned>(__builtin_ctzll(mask));
#else
  unsigned j = 0;
  while ((mask & 1u) == 0) mask >>= 1, ++j;
  return j;
#endif
}

// Quantised squared distances (dx^2 + dy^2) + dz^2 of the points of num_blocks blocks (3 units
// each) from qn into d2 (exact: |d| <= 2^15 per axis, the sum below 2^31); returns their minimum as
// a float (a monotone rounding, so the minimum's lanes are among those equal to it).
inline float BlockDistance2(const detail::StGridUnit* blocks, std::uint32_t num_blocks, const std::int32_t* qn,
                            std::int32_t* d2) {
#ifdef __SSE2__
  const __m128i qxy = _mm_set1_epi32(static_cast<int>((static_cast<std::uint32_t>(qn[1]) << 16) | (static_cast<std::uint32_t>(qn[0]) & 0xFFFFu)));
  const __m128i qz = _mm_set1_epi16(static_cast<short>(qn[2]));
  __m128 m = _mm_set1_ps(std::numeric_limits<float>::infinity());
  for (std::uint32_t b = 0; b < num_blocks; ++b) {
    const __m128i* u = reinterpret_cast<const __m128i*>(blocks + 3 * b);
    const __m128i dxy0 = _mm_sub_epi16(_mm_load_si128(u), qxy), dxy1 = _mm_sub_epi16(_mm_load_si128(u + 1), qxy);
    const __m128i dz = _mm_sub_epi16(_mm_load_si128(u + 2), qz);
    const __m128i z0 = _mm_unpacklo_epi16(dz, _mm_setzero_si128()), z1 = _mm_unpackhi_epi16(dz, _mm_setzero_si128());
    const __m128i d0 = _mm_add_epi32(_mm_madd_epi16(dxy0, dxy0), _mm_madd_epi16(z0, z0));
    const __m128i d1 = _mm_add_epi32(_mm_madd_epi16(dxy1, dxy1), _mm_madd_epi16(z1, z1));
    _mm_store_si128(reinterpret_cast<__m128i*>(d2 + 8 * b), d0);
    _mm_store_si128(reinterpret_cast<__m128i*>(d2 + 8 * b + 4), d1);
    m = _mm_min_ps(m, _mm_min_ps(_mm_cvtepi32_ps(d0), _mm_cvtepi32_ps(d1)));
  }
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(m);
#else
  float m = std::numeric_limits<float>::infinity();
  for (std::uint32_t b = 0; b < num_blocks; ++b) {
    std::int16_t v[24];
    std::memcpy(v, blocks + 3 * b, sizeof v);
    for (int j = 0; j < 8; ++j) {
      const std::int32_t dx = v[2 * j] - qn[0], dy = v[2 * j + 1] - qn[1], dz = v[16 + j] - qn[2];
      d2[8 * b + j] = (dx * dx + dy * dy) + dz * dz;
      m = std::min(m, static_cast<float>(d2[8 * b + j]));
    }
  }
  return m;
#endif
}

// Lanes (bit j for value j) of the quantised distances v[0, 8 num_blocks) that are at most t
// (num_blocks <= 8). With SSE2 the compares of 16 values are packed (saturating, so -1 and 0 stay)
// into bytes for one movemask: 12 instead of 24 instructions per 8 values (-52 Ir per query).
inline std::uint64_t AtMost(const std::int32_t* v, std::uint32_t num_blocks, std::int32_t t) {
#ifdef __SSE2__
  const __m128i tt = _mm_set1_epi32(t);
  const auto gt8 = [&](std::uint32_t b) {
    const __m128i* x = reinterpret_cast<const __m128i*>(v + 8 * b);
    return _mm_packs_epi32(_mm_cmpgt_epi32(_mm_load_si128(x), tt), _mm_cmpgt_epi32(_mm_load_si128(x + 1), tt));
  };
  std::uint64_t above = 0;
  std::uint32_t b = 0;
  for (; b + 2 <= num_blocks; b += 2) {
    above |= std::uint64_t{static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(gt8(b), gt8(b + 1))))} << 8 * b;
  }
  if (b < num_blocks) {
    const __m128i g = gt8(b);
    above |= std::uint64_t{static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(g, g))) & 0xFFu} << 8 * b;
  }
  return ~above;
#else
  std::uint64_t pass = 0;
  for (std::uint32_t j = 0; j < 8 * num_blocks; ++j) pass |= v[j] <= t ? std::uint64_t{1} << j : 0u;
  return pass;
#endif
}
// Proposes the points of one cell (qn: the query against its corner) to nearest, 64 at a time:
// the quantised distances of all of them, then the threshold becomes min(t, U), U the threshold
// once the quantised-nearest point is offered (its exact distance is at most (sqrt(m) + sqrt(3)
// E) / w, see QuantScreen::after; that point is within U, so it is proposed whenever U lowers t),
// and the points within it are proposed: only those within quantisation resolution of the best
// get the exact test (a one-pass screen against the radius ran about 15 per query), and the
// scan's pruning does not wait for their (p, v) reads.
inline void ScanCell(const CellRef& cell, const std::int32_t* qn, Nearest* nearest) {
  alignas(16) std::int32_t d2[64];
  for (std::uint32_t s0 = 0; s0 < cell.count; s0 += 64) {
    const std::uint32_t num = std::min(64u, cell.count - s0);
    const float m = BlockDistance2(cell.record + 3 * (s0 / 8), (num + 7) / 8, qn, d2);
    if (m > static_cast<float>(nearest->t)) continue;  // then every lane is above t (monotone rounding)
    const std::int32_t t = nearest->t = std::min(nearest->t, nearest->screen.after(m));
    std::uint64_t pass = AtMost(d2, (num + 7) / 8, t);
    if (num < 64) pass &= (std::uint64_t{1} << num) - 1;
    for (; pass != 0; pass &= pass - 1) nearest->propose(cell, s0 + LowestBit(pass), d2[LowestBit(pass)]);
  }
}

// Dense bins: the query's own cell first (it holds q, so usually the nearest point: its best
// distance then excludes whole planes of neighbours by CellGaps, without reading their boxes), then
// the neighbours within the best distance by their box, sorted into visits (scanned by the
// caller). See Nearest for why this visit order keeps the hits of the sorted one. BinT is the
// grid's bin type.
template <class BinT>
void DenseVisits(const BinT& b, const std::int32_t* cell, CellVisit* visits, int* num_visits, Nearest* nearest) {
  // The query cell in the grown table; outside it no table cell is within one cell.
  const std::int64_t gx = std::int64_t{cell[0]} - b.lo[0] + 1;
  const std::int64_t gy = std::int64_t{cell[1]} - b.lo[1] + 1;
  const std::int64_t gz = std::int64_t{cell[2]} - b.lo[2] + 1;
  const std::int64_t g1 = b.n[1] + 2, g2 = b.n[2] + 2;
  if (!(gx >= 0 && gx < b.n[0] + 2 && gy >= 0 && gy < g1 && gz >= 0 && gz < g2)) return;
  unsigned occupied = b.occupancy[static_cast<std::size_t>((gx * g1 + gy) * g2 + gz)];
  // Table index of the query cell (outside the table on its rim; then only neighbours are in it).
  const std::int64_t own = ((gx - 1) * b.n[1] + (gy - 1)) * b.n[2] + (gz - 1);
  const auto* records = b.records.get();
  const auto* boxes = b.cell_boxes.data();
  const std::int32_t* q = nearest->screen.q;
  constexpr unsigned kOwnBit = 13;  // offset (0, 0, 0)
  const BoxQuery own_bq = BoxQuery::Own(q);
  // The own cell's box is read by its index, not behind the occupancy word (its count says
  // whether it is empty), and its record is prefetched at once: the box and the occupancy word
  // load in parallel and the record's miss starts one load earlier. The occupied branch on the
  // occupancy word came after two dependent loads (standalone replica of BM_HashGridQuery/30,
  // thread CPU time: 157 -> 151 ns; callgrind +9 Ir per query).
  if (static_cast<std::uint64_t>(gx - 1) < static_cast<std::uint64_t>(b.n[0]) &&
      static_cast<std::uint64_t>(gy - 1) < static_cast<std::uint64_t>(b.n[1]) &&
      static_cast<std::uint64_t>(gz - 1) < static_cast<std::uint64_t>(b.n[2])) {
    const auto& box = boxes[own];
    __builtin_prefetch(records + box.record);
    if (box.count != 0 && CellBoxDistance2(box, own_bq) <= nearest->t) {
      ScanCell(CellRef{records + box.record, box.count, kOwnBit}, q, nearest);
    }
  }
  occupied &= ~(1u << kOwnBit);
  const CellGaps gaps(own_bq);
  occupied &= ~gaps.excluded(nearest->t);
  for (; occupied != 0; occupied &= occupied - 1) {
    const unsigned bit = LowestBit(occupied);
    const auto& box = boxes[own + b.neighbour_offset[bit]];
    const BoxQuery bq = own_bq.shifted(bit);
    const std::int32_t bd2 = CellBoxDistance2(box, bq);
    if (bd2 > nearest->t) continue;
    __builtin_prefetch(records + box.record);
    InsertVisit(CellVisit{bd2, {bq.v[3], bq.v[4], bq.v[5]}, CellRef{records + box.record, box.count, bit}}, visits, num_visits);
  }
}

}  // namespace

void StHashGrid::column_range(const Bin& b, std::int32_t x, std::int32_t y, std::int32_t z0,
                              std::int32_t z1, std::uint32_t* begin, std::uint32_t* end) const {
  // Cell-index range [begin, end) of column (x, y), z in [z0, z1] (sparse bins).
  const auto first = std::lower_bound(b.keys.begin(), b.keys.end(), PackKey(x, y, z0));
  const auto last = std::upper_bound(first, b.keys.end(), PackKey(x, y, z1));
  *begin = static_cast<std::uint32_t>(first - b.keys.begin());
  *end = static_cast<std::uint32_t>(last - b.keys.begin());
}

StGridHit StHashGrid::query(const Vec3& q, double t_s, double cap_m) const {
  StGridHit hit;
  if (num_points_ == 0 || bins_.empty()) return hit;  // +infinity: nothing moves
  hit.bin = nearest_bin(t_s);
  const double c = options_.cell_size_m;
  const double radius = std::min(c, cap_m);
  {
    std::atomic<int>& scans = scans_[static_cast<std::size_t>(hit.bin)];
    if (scans.load(std::memory_order_relaxed) < options_.scan_queries_before_build &&
        scans.fetch_add(1, std::memory_order_relaxed) < options_.scan_queries_before_build) {
      return scan_all(q, hit.bin, radius);
    }
  }
  const Bin& b = bin(hit.bin);
  const double qv[3] = {q.x(), q.y(), q.z()};
  const double* motion = motion_.data();
  const Unit* records = b.records.get();
  // Only points closer than the search radius matter: anything else is reported as "at least it".
  Nearest nearest;
  nearest.best2 = radius * radius;
  std::int32_t cell[3];
  nearest.screen = MakeQuantScreen(qv, c, inv_cell_, inv_unit_, radius, b.quantised, cell);
  nearest.t = nearest.screen.threshold(nearest.best2);
  nearest.motion = motion;
  nearest.dt = b.dt_s;
  nearest.qv = qv;
  CellVisit visits[27];
  int num_visits = 0;
  if (b.dense) {
    DenseVisits(b, cell, visits, &num_visits, &nearest);
  } else {
    // The (at most 27) non-empty cells whose box is within the radius, sorted.
    const std::int32_t* q0 = nearest.screen.q;
    std::uint32_t pos = 0;
    for (int ox : kScanOrder) {
      for (int oy : kScanOrder) {
        std::uint32_t c0 = 0, c1 = 0;
        column_range(b, cell[0] + ox, cell[1] + oy, cell[2] - 1, cell[2] + 1, &c0, &c1);
        for (std::uint32_t k = c0; k < c1; ++k, ++pos) {
          const CellBox& box = b.cell_boxes[k];
          const std::int32_t oz = KeyZ(b.keys[k]) - cell[2];
          CellVisit visit{0, {q0[0] - kQuantum * ox, q0[1] - kQuantum * oy, q0[2] - kQuantum * oz},
                          CellRef{records + box.record, box.count, pos}};
          visit.bd2 = CellBoxDistance2(box, BoxQuery::Own(visit.qn));
          if (visit.bd2 > nearest.t) continue;
          __builtin_prefetch(visit.cell.record);
          InsertVisit(visit, visits, &num_visits);
        }
      }
    }
  }
  for (int v = 0; v < num_visits && visits[v].bd2 <= nearest.t; ++v) ScanCell(visits[v].cell, visits[v].qn, &nearest);
  nearest.flush();
  SetNearest(motion, b.dt_s, nearest.best_i, nearest.best2, radius, &hit);
  return hit;
}

double StHashGrid::distance_capped(const Vec3& q, double t_s, double cap_m) const {
  return std::min(query(q, t_s, cap_m).distance_m, cap_m);
}

double StHashGrid::distance(const Vec3& q, double t_s) const { return query(q, t_s).distance_m; }

}  // namespace spot
