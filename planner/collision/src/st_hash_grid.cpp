// Spatio-temporal hash grid (SPOT paper, Algorithms 1 and 2). See the header for the contract.
//
// Why this layout: Alg. 2 is called for every tree node and every edge sample, so a query must be a
// handful of array reads. Per bin the points are counting-sorted by cell in (x, y, z) order. A
// dense bin keeps, for every cell around it, the list of its non-empty neighbour cells, so a query
// reads its candidates from one list (clipping 9 columns and testing 27 cells for emptiness was a
// third of a query's instructions). The search radius starts at the cell size (anything farther is
// reported as "at least c" anyway); the cells are scanned nearest bounding box first, so the best
// distance drops early and the cell and chunk box tests (SSE2, x and y in one register) prune most
// of them. A chunk (8 points) is one cache line: box and point indices.
// Positions are recomputed as p + v * dt rather than stored per bin: per-bin SoA doubles (tried:
// 1 490 instead of 1 990 instructions per query) made the 81 bins about 14 MB instead of 6, and
// random queries over all bins got slower (945 against 683 ns CPU, loaded machine), not faster.
#include "spot/collision/st_hash_grid.hpp"

#include <algorithm>
#include <cmath>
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
std::int64_t PackKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kOff = std::int64_t{1} << 20;
  return ((x + kOff) << 42) | ((y + kOff) << 21) | (z + kOff);
}

}  // namespace

void StHashGrid::build(const std::vector<Vec3>& points, const std::vector<Vec3>& velocities,
                       double t_start_s, const StHashGridOptions& options) {
  options_ = options;
  t_start_s_ = t_start_s;
  inv_cell_ = 1.0 / options_.cell_size_m;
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
  for (const ScanBlock& blk : scan_blocks_) {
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
  for (const Bin& b : bins_) c += b.cell_start.empty() ? 0 : 1;
  return c;
}

std::size_t StHashGrid::built_bin_bytes() const {
  std::size_t bytes = 0;
  for (const Bin& b : bins_) {
    bytes += b.chunks.capacity() * sizeof(Chunk) +
             b.cell_boxes.capacity() * sizeof(CellBox) + b.cell_start.capacity() * sizeof(std::uint32_t) +
             b.keys.capacity() * sizeof(std::int64_t) +
             (b.near_start.capacity() + b.near_cells.capacity()) * sizeof(std::uint32_t);
  }
  return bytes;
}

namespace {

// Positions p + v dt of the n points of motion (6 doubles each) into prop, their cells into cell
// and their 6-bit Morton code of the c / 4 sub-cells inside the cell into morton; lo and hi
// receive the inclusive cell extent per axis.
inline void PropagatePoints(const double* motion, std::size_t n, double dt, double inv_cell,
                            double* prop, std::int32_t* cell, std::uint8_t* morton,
                            std::int32_t* lo_out, std::int32_t* hi_out) {
  const double sub_inv = 4.0 * inv_cell;  // Morton sub-cells of c / 4 inside a cell
  std::int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX};
  std::int32_t hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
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

// Fills b->near_start / near_cells (see the Bin comment) from b->lo, b->n and b->cell_start:
// every non-empty cell is entered into the lists of the 27 grown cells around it (a counting pass,
// then a filling pass), so the cost follows the occupied cells, not the table (most of a bin's
// table is empty space: filling every grown cell's list by looking at its 27 cells cost 40 % of
// the bin build). Each list is in table order, (x, y, z) lexicographic.
template <class BinT>
void BuildNearLists(BinT* b) {
  const std::int64_t n0 = b->n[0], n1 = b->n[1], n2 = b->n[2];
  const std::int64_t g1 = n1 + 2, g2 = n2 + 2;
  const std::size_t grown = static_cast<std::size_t>((n0 + 2) * g1 * g2);
  std::vector<std::uint32_t> occupied;
  for (std::size_t cell = 0; cell + 1 < b->cell_start.size(); ++cell) {
    if (b->cell_start[cell] != b->cell_start[cell + 1]) occupied.push_back(static_cast<std::uint32_t>(cell));
  }
  b->near_start.assign(grown + 1, 0);
  // Grown index of the table cell's own position is centre + offsets; the 27 neighbours are the
  // 3 x 3 x 3 block of grown cells at (ix, iy, iz) .. (ix + 2, iy + 2, iz + 2).
  auto for_block = [&](std::uint32_t cell, auto&& f) {
    const std::int64_t iz = cell % n2, iy = (cell / n2) % n1, ix = cell / (n2 * n1);
    for (std::int64_t x = ix; x <= ix + 2; ++x) {
      for (std::int64_t y = iy; y <= iy + 2; ++y) {
        const std::int64_t base = (x * g1 + y) * g2 + iz;
        for (std::int64_t z = 0; z < 3; ++z) f(static_cast<std::size_t>(base + z));
      }
    }
  };
  for (const std::uint32_t cell : occupied) for_block(cell, [&](std::size_t g) { ++b->near_start[g + 1]; });
  std::partial_sum(b->near_start.begin(), b->near_start.end(), b->near_start.begin());
  b->near_cells.resize(b->near_start[grown]);
  std::vector<std::uint32_t> fill(b->near_start.begin(), b->near_start.end() - 1);
  for (const std::uint32_t cell : occupied) {
    for_block(cell, [&](std::size_t g) { b->near_cells[fill[g]++] = cell; });
  }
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
  PropagatePoints(motion_.data(), n, b.dt_s, inv_cell_, prop.data(), cell.data(), morton.data(), lo, hi);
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
  // 2. Inside each cell: Morton order, then chunks of up to 8 points with a bounding box. The box
  //    is rounded outward (float never shrinks it below a stored point); rounding the extreme
  //    coordinate once equals the min/max of the rounded coordinates (rounding is monotone).
  const std::size_t num_cells = point_start.size() - 1;
  std::size_t num_chunks = 0;  // exactly, so that a 64-byte chunk array holds no slack
  for (std::size_t c = 0; c < num_cells; ++c) num_chunks += (point_start[c + 1] - point_start[c] + 7) / 8;
  b.chunks.reserve(num_chunks);
  b.cell_start.assign(num_cells + 1, 0);
  b.cell_boxes.resize(num_cells);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  for (std::size_t c = 0; c < num_cells; ++c) {
    const std::uint32_t a0 = point_start[c], a1 = point_start[c + 1];
    b.cell_start[c] = static_cast<std::uint32_t>(b.chunks.size());
    CellBox box;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = kInfF;
      box.hi[a] = -kInfF;
    }
    if (a1 - a0 > 1) MortonSortCell(morton.data(), a0, a1, scratch.data(), order.data());
    for (std::uint32_t c0 = a0; c0 < a1; c0 += 8) {
      Chunk ch{};
      const std::uint32_t c1 = std::min<std::uint32_t>(c0 + 8, a1);
      ch.count = c1 - c0;
      std::copy(order.begin() + c0, order.begin() + c1, ch.idx);
      double mn[3] = {kInf, kInf, kInf}, mx[3] = {-kInf, -kInf, -kInf};
      for (std::uint32_t j = c0; j < c1; ++j) {
        const double* p = prop.data() + 3 * static_cast<std::size_t>(order[j]);
        for (int a = 0; a < 3; ++a) {
          mn[a] = std::min(mn[a], p[a]);
          mx[a] = std::max(mx[a], p[a]);
        }
      }
      for (int a = 0; a < 3; ++a) {
        ch.lo[a] = mn[a] == kInf ? kInfF : NextDown(static_cast<float>(mn[a]));
        ch.hi[a] = mx[a] == -kInf ? -kInfF : NextUp(static_cast<float>(mx[a]));
        box.lo[a] = std::min(box.lo[a], ch.lo[a]);
        box.hi[a] = std::max(box.hi[a], ch.hi[a]);
      }
      b.chunks.push_back(ch);
    }
    box.k0 = b.cell_start[c];
    box.k1 = static_cast<std::uint32_t>(b.chunks.size());
    b.cell_boxes[c] = box;
  }
  b.cell_start[num_cells] = static_cast<std::uint32_t>(b.chunks.size());
  if (b.dense) BuildNearLists(&b);
}

int StHashGrid::nearest_bin(double t_s) const {
  const int last = static_cast<int>(bins_.size()) - 1;
  const double x = (t_s - t_start_s_) / options_.time_bin_s;
  if (!(x > 0.0)) return 0;  // also NaN
  if (x >= last) return std::max(last, 0);
  return std::min(last, static_cast<int>(FastFloor(x + 0.5)));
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

// A cell to scan: its box lower bound and its chunk range.
struct CellVisit {
  double lb2;
  std::uint32_t k0, k1;
};

// Adds the cell to visits if it is non-empty and its box is closer than sqrt(best2); visits stay
// sorted by (lb2, insertion order): deterministic. Box is the grid's cell box type.
template <class Box>
inline void AddCellVisit(const Box& box, const double* qv, double best2, CellVisit* visits,
                         int* num_visits) {
  const std::uint32_t k0 = box.k0, k1 = box.k1;
  if (k0 == k1) return;
  const double lb2 = BoxDistance2(box.lo, box.hi, qv);
  if (lb2 >= best2) return;
  int j = (*num_visits)++;
  while (j > 0 && visits[j - 1].lb2 > lb2) {
    visits[j] = visits[j - 1];
    --j;
  }
  visits[j] = CellVisit{lb2, k0, k1};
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

// The nearest of the points idx[0, cnt) (cnt <= 8) if it is closer than best2: returns its
// squared distance and sets *best_i to its index; otherwise returns best2. Same result as the
// sequential "if (d2 < best2) take it" loop: the distances first, then two independent minimum
// chains that, like that loop, skip NaN; the point is the first one holding the minimum, which is
// the one the sequential loop keeps.
inline double ChunkNearest(const std::uint32_t* idx, std::uint32_t cnt, const double* motion,
                           double dt, const double* qv, double best2, std::uint32_t* best_i) {
  double d[8];
  for (std::uint32_t j = 0; j < cnt; ++j) {
    d[j] = PointDistance2(motion + 6 * static_cast<std::size_t>(idx[j]), dt, qv);
  }
  double m0 = best2, m1 = best2;
  std::uint32_t j = 0;
  for (; j + 1 < cnt; j += 2) {
    m0 = d[j] < m0 ? d[j] : m0;
    m1 = d[j + 1] < m1 ? d[j + 1] : m1;
  }
  if (j < cnt) m0 = d[j] < m0 ? d[j] : m0;
  const double m = m1 < m0 ? m1 : m0;
  if (m < best2) {
    std::uint32_t first = 0;
    while (d[first] != m) ++first;
    *best_i = idx[first];
  }
  return m;
}

// Scans the visits nearest box first until a box lies beyond the best distance: chunk boxes prune
// inside a cell. Chunk is the grid's chunk type.
template <class Chunk>
inline void ScanVisits(const CellVisit* visits, int num_visits, const Chunk* chunks,
                       const double* motion, double dt, const double* qv, double* best2_io,
                       std::uint32_t* best_j_io) {
  double best2 = *best2_io;
  std::uint32_t best_j = *best_j_io;
  for (int v = 0; v < num_visits && visits[v].lb2 < best2; ++v) {
    for (std::uint32_t k = visits[v].k0; k < visits[v].k1; ++k) {
      const Chunk& ch = chunks[k];
      if (BoxDistance2(ch.lo, ch.hi, qv) >= best2) continue;
      best2 = ChunkNearest(ch.idx, ch.count, motion, dt, qv, best2, &best_j);
    }
  }
  *best2_io = best2;
  *best_j_io = best_j;
}

}  // namespace

void StHashGrid::column_range(const Bin& b, std::int32_t x, std::int32_t y, std::int32_t z0,
                              std::int32_t z1, std::uint32_t* begin, std::uint32_t* end) const {
  // Cell-index range (not chunk range) [begin, end) of column (x, y), z in [z0, z1] (sparse bins).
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
  const std::int32_t cx = CellOf(q.x(), inv_cell_);
  const std::int32_t cy = CellOf(q.y(), inv_cell_);
  const std::int32_t cz = CellOf(q.z(), inv_cell_);
  // Only points closer than the search radius matter: anything else is reported as "at least it".
  double best2 = radius * radius;
  std::uint32_t best_i = UINT32_MAX;
  const double qv[3] = {q.x(), q.y(), q.z()};
  const Chunk* chunks = b.chunks.data();
  const CellBox* boxes = b.cell_boxes.data();
  // 1. The (at most 27) non-empty cells whose box is closer than the radius, nearest first: the
  //    first cells scanned usually hold the nearest point, and the scan stops at the first cell
  //    box beyond the best distance.
  CellVisit visits[27];
  int num_visits = 0;
  if (b.dense) {
    // The query cell in the grown table; outside it no table cell is within one cell.
    const std::int64_t gx = std::int64_t{cx} - b.lo[0] + 1;
    const std::int64_t gy = std::int64_t{cy} - b.lo[1] + 1;
    const std::int64_t gz = std::int64_t{cz} - b.lo[2] + 1;
    const std::int64_t g0 = b.n[0] + 2, g1 = b.n[1] + 2, g2 = b.n[2] + 2;
    if (gx >= 0 && gx < g0 && gy >= 0 && gy < g1 && gz >= 0 && gz < g2) {
      const std::size_t g = static_cast<std::size_t>((gx * g1 + gy) * g2 + gz);
      const std::uint32_t* near = b.near_cells.data();
      for (std::uint32_t j = b.near_start[g]; j < b.near_start[g + 1]; ++j) {
        AddCellVisit(boxes[near[j]], qv, best2, visits, &num_visits);
      }
    }
  } else {
    for (int ox : kScanOrder) {
      for (int oy : kScanOrder) {
        std::uint32_t c0 = 0, c1 = 0;
        column_range(b, cx + ox, cy + oy, cz - 1, cz + 1, &c0, &c1);
        for (std::uint32_t cell = c0; cell < c1; ++cell) {
          AddCellVisit(boxes[cell], qv, best2, visits, &num_visits);
        }
      }
    }
  }
  // The visits' first chunks are independent loads: start them all before the scan's dependent
  // chain (box, then points) needs them.
  for (int v = 0; v < num_visits; ++v) __builtin_prefetch(chunks + visits[v].k0);
  const double dt = b.dt_s;
  const double* motion = motion_.data();
  ScanVisits(visits, num_visits, chunks, motion, dt, qv, &best2, &best_i);
  SetNearest(motion, dt, best_i, best2, radius, &hit);
  return hit;
}

double StHashGrid::distance_capped(const Vec3& q, double t_s, double cap_m) const {
  return std::min(query(q, t_s, cap_m).distance_m, cap_m);
}

double StHashGrid::distance(const Vec3& q, double t_s) const { return query(q, t_s).distance_m; }

}  // namespace spot
