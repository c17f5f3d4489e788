// Spatio-temporal hash grid (SPOT paper, Algorithms 1 and 2). See the header for the contract.
//
// Why this layout: Alg. 2 is called for every tree node and every edge sample, so a query must be a
// handful of array reads. Per bin the points are counting-sorted by cell in (x, y, z) order; the
// three z cells of a column are then one contiguous range, so the 27-cell scan is 9 range scans.
// The search radius starts at the cell size (anything farther is reported as "at least c" anyway),
// and a column whose x-y slab is farther than the best distance so far is skipped.
#include "spot/collision/st_hash_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace spot {

namespace {

// Cell coordinates are clamped to +-2^20 (2 000 km at c = 2 m) so they pack into 21 bits each.
constexpr std::int64_t kCellLimit = (std::int64_t{1} << 20) - 2;

std::int32_t CellOf(double x, double inv_cell) {
  const double f = std::floor(x * inv_cell);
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
  points_.clear();
  max_speed_mps_ = 0.0;
  const std::size_t n = std::min(points.size(), velocities.size());
  num_points_ = n;
  const int num_bins =
      std::max(1, static_cast<int>(std::lround(options_.horizon_s / options_.time_bin_s)) + 1);
  bins_.resize(static_cast<std::size_t>(num_bins));
  if (n == 0) return;
  for (std::size_t i = 0; i < n; ++i) max_speed_mps_ = std::max(max_speed_mps_, velocities[i].norm());
  points_.resize(3 * n * static_cast<std::size_t>(num_bins));

  std::vector<Vec3> prop(n);
  std::vector<std::int32_t> cell(3 * n);
  std::vector<std::uint32_t> slot(n);
  for (int k = 0; k < num_bins; ++k) {
    Bin& b = bins_[static_cast<std::size_t>(k)];
    b.first = static_cast<std::size_t>(k) * n;
    const double dt = k * options_.time_bin_s;
    std::int32_t lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX};
    std::int32_t hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
    for (std::size_t i = 0; i < n; ++i) {
      prop[i] = points[i] + velocities[i] * dt;
      for (int a = 0; a < 3; ++a) {
        const std::int32_t c = CellOf(prop[i][a], inv_cell_);
        cell[3 * i + a] = c;
        lo[a] = std::min(lo[a], c);
        hi[a] = std::max(hi[a], c);
      }
    }
    std::int64_t ext[3];
    for (int a = 0; a < 3; ++a) ext[a] = std::int64_t{hi[a]} - lo[a] + 1;
    const std::int64_t cells = ext[0] * ext[1] * ext[2];
    b.dense = cells <= options_.max_dense_cells_per_bin;
    if (b.dense) {
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = lo[a];
        b.n[a] = static_cast<std::int32_t>(ext[a]);
      }
      // Counting sort by dense cell index.
      b.cell_start.assign(static_cast<std::size_t>(cells) + 1, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t idx = ((std::int64_t{cell[3 * i]} - lo[0]) * ext[1] +
                                  (cell[3 * i + 1] - lo[1])) * ext[2] + (cell[3 * i + 2] - lo[2]);
        slot[i] = static_cast<std::uint32_t>(idx);
        ++b.cell_start[static_cast<std::size_t>(idx) + 1];
      }
      std::partial_sum(b.cell_start.begin(), b.cell_start.end(), b.cell_start.begin());
      std::vector<std::uint32_t> fill(b.cell_start.begin(), b.cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t dst = 3 * (b.first + fill[slot[i]]++);
        points_[dst] = prop[i].x();
        points_[dst + 1] = prop[i].y();
        points_[dst + 2] = prop[i].z();
      }
    } else {
      // Sparse fallback: sort (key, index) pairs, keep unique keys with their start offsets.
      std::vector<std::pair<std::int64_t, std::uint32_t>> order(n);
      for (std::size_t i = 0; i < n; ++i) {
        order[i] = {PackKey(cell[3 * i], cell[3 * i + 1], cell[3 * i + 2]),
                    static_cast<std::uint32_t>(i)};
      }
      std::sort(order.begin(), order.end());
      b.keys.clear();
      b.cell_start.clear();
      for (std::size_t j = 0; j < n; ++j) {
        if (j == 0 || order[j].first != order[j - 1].first) {
          b.keys.push_back(order[j].first);
          b.cell_start.push_back(static_cast<std::uint32_t>(j));
        }
        const std::size_t dst = 3 * (b.first + j);
        const Vec3& p = prop[order[j].second];
        points_[dst] = p.x();
        points_[dst + 1] = p.y();
        points_[dst + 2] = p.z();
      }
      b.cell_start.push_back(static_cast<std::uint32_t>(n));
    }
  }
}

int StHashGrid::nearest_bin(double t_s) const {
  const int last = static_cast<int>(bins_.size()) - 1;
  const double x = (t_s - t_start_s_) / options_.time_bin_s;
  if (!(x > 0.0)) return 0;  // also NaN
  if (x >= last) return std::max(last, 0);
  return std::min(last, static_cast<int>(std::floor(x + 0.5)));
}

int StHashGrid::num_sparse_bins() const {
  int c = 0;
  for (const Bin& b : bins_) c += b.dense ? 0 : 1;
  return c;
}

void StHashGrid::column_range(const Bin& b, std::int32_t x, std::int32_t y, std::int32_t z0,
                              std::int32_t z1, std::uint32_t* begin, std::uint32_t* end) const {
  *begin = *end = 0;
  if (b.dense) {
    const std::int64_t ix = std::int64_t{x} - b.lo[0];
    const std::int64_t iy = std::int64_t{y} - b.lo[1];
    if (ix < 0 || ix >= b.n[0] || iy < 0 || iy >= b.n[1]) return;
    const std::int64_t iz0 = std::max<std::int64_t>(std::int64_t{z0} - b.lo[2], 0);
    const std::int64_t iz1 = std::min<std::int64_t>(std::int64_t{z1} - b.lo[2], b.n[2] - 1);
    if (iz0 > iz1) return;
    const std::int64_t base = (ix * b.n[1] + iy) * b.n[2];
    *begin = b.cell_start[static_cast<std::size_t>(base + iz0)];
    *end = b.cell_start[static_cast<std::size_t>(base + iz1 + 1)];
    return;
  }
  const auto first = std::lower_bound(b.keys.begin(), b.keys.end(), PackKey(x, y, z0));
  const auto last = std::upper_bound(first, b.keys.end(), PackKey(x, y, z1));
  *begin = b.cell_start[static_cast<std::size_t>(first - b.keys.begin())];
  *end = b.cell_start[static_cast<std::size_t>(last - b.keys.begin())];
}

StGridHit StHashGrid::query(const Vec3& q, double t_s) const {
  StGridHit hit;
  if (num_points_ == 0 || bins_.empty()) return hit;  // +infinity: nothing moves
  hit.bin = nearest_bin(t_s);
  const Bin& b = bins_[static_cast<std::size_t>(hit.bin)];
  const double c = options_.cell_size_m;
  const std::int32_t cx = CellOf(q.x(), inv_cell_);
  const std::int32_t cy = CellOf(q.y(), inv_cell_);
  const std::int32_t cz = CellOf(q.z(), inv_cell_);
  // Only points closer than c matter: anything else is reported as "at least c".
  double best2 = c * c;
  std::size_t best_i = static_cast<std::size_t>(-1);
  // Offsets of the query inside its own cell along x and y (for the column lower bounds).
  const double fx = q.x() - cx * c;
  const double fy = q.y() - cy * c;
  static constexpr int kOrder[3] = {0, -1, 1};
  const double* base = points_.data() + 3 * b.first;
  for (int ox : kOrder) {
    const double gx = ox < 0 ? fx : (ox > 0 ? c - fx : 0.0);
    for (int oy : kOrder) {
      const double gy = oy < 0 ? fy : (oy > 0 ? c - fy : 0.0);
      if (gx * gx + gy * gy >= best2) continue;
      std::uint32_t i0 = 0, i1 = 0;
      column_range(b, cx + ox, cy + oy, cz - 1, cz + 1, &i0, &i1);
      for (std::uint32_t i = i0; i < i1; ++i) {
        const double* p = base + 3 * static_cast<std::size_t>(i);
        const double dx = p[0] - q.x(), dy = p[1] - q.y(), dz = p[2] - q.z();
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < best2) {
          best2 = d2;
          best_i = i;
        }
      }
    }
  }
  if (best_i != static_cast<std::size_t>(-1)) {
    const double* p = base + 3 * best_i;
    hit.point = Vec3(p[0], p[1], p[2]);
    hit.distance_m = std::sqrt(best2);
    hit.exact = true;
  } else {
    hit.distance_m = c;
  }
  return hit;
}

double StHashGrid::distance(const Vec3& q, double t_s) const { return query(q, t_s).distance_m; }

}  // namespace spot
