// Occupancy grid of the SUPER baseline.
//
// Why this update model: ROG-Map (SUPER's map) is a log-odds grid that caches, per scan, how many
// returns end in each cell and how many rays cross it, then applies one update per cell with "hits
// win": hit_count * l_hit if any return ended there, else miss_count * l_miss. A single crossing
// ray therefore can never erase a cell some return of the same scan ended in.
// The weighting matters among moving obstacles: free space seen a few times sits at logit(0.12),
// and with one l_hit per scan a cell needs four scans of returns to turn occupied, but the leading
// face of a 0.5 m/s obstacle stays in a 0.1 m cell for about one 5 Hz scan, so the face that comes
// toward the vehicle was never mapped (super-5 flew into it). With n returns per cell (several
// beams per 0.1 m cell within a few metres) the face turns occupied in the scan that sees it.
// Clearing is weighted the same way, so a moving obstacle's trail is erased by one scan through it
// when many rays cross it, and lingers longer where few do.
#include "spot/super/occupancy_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot::super {
namespace {

// Largest vertical gap between two free beams that is bridged [cells].
constexpr int kBeamGapCells = 4;

double Logit(double p) { return std::log(p / (1.0 - p)); }

// 3-D DDA over the cells of segment a-b (Amanatides and Woo). visit(x, y, z) -> false stops.
// The walk state is held in scalars (not arrays indexed by the axis) so that it stays in registers:
// this loop runs for every cell of every ray of a scan.
template <typename Visit>
void Dda(const Vec3& a, const Vec3& b, const Vec3& grid_origin, double res, Visit&& visit) {
  const Vec3 ga = (a - grid_origin) / res;
  const Vec3 gb = (b - grid_origin) / res;
  int cell[3], last[3];
  for (int k = 0; k < 3; ++k) {
    cell[k] = static_cast<int>(std::floor(ga[k]));
    last[k] = static_cast<int>(std::floor(gb[k]));
  }
  const Vec3 d = gb - ga;
  int step[3];
  double t_max[3], t_delta[3];
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0.0) {
      step[k] = 1;
      t_max[k] = (cell[k] + 1.0 - ga[k]) / d[k];
      t_delta[k] = 1.0 / d[k];
    } else if (d[k] < 0.0) {
      step[k] = -1;
      t_max[k] = (ga[k] - cell[k]) / -d[k];
      t_delta[k] = -1.0 / d[k];
    } else {
      step[k] = 0;
      t_max[k] = std::numeric_limits<double>::infinity();
      t_delta[k] = std::numeric_limits<double>::infinity();
    }
  }
  // The walk crosses exactly |last - cell| boundaries per axis; the count bounds the loop even when
  // rounding makes t_max disagree with floor() at the far end.
  int remaining = std::abs(last[0] - cell[0]) + std::abs(last[1] - cell[1]) + std::abs(last[2] - cell[2]);
  int cx = cell[0], cy = cell[1], cz = cell[2];
  const int lx = last[0], ly = last[1], lz = last[2];
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  if (!visit(cx, cy, cz)) return;
  while (remaining-- > 0) {
    // The axis with the smallest t_max (the lowest axis on ties).
    int k = 0;
    double tk = tx;
    if (ty < tk) {
      k = 1;
      tk = ty;
    }
    if (tz < tk) k = 2;
    // Never step an axis that has already reached its last cell (rounding at the far end): take
    // the smallest t_max among the others (the lowest axis on ties).
    if ((k == 0 && cx == lx) || (k == 1 && cy == ly) || (k == 2 && cz == lz)) {
      int alt = -1;
      double ta = 0.0;
      if (cx != lx) {
        alt = 0;
        ta = tx;
      }
      if (cy != ly && (alt < 0 || ty < ta)) {
        alt = 1;
        ta = ty;
      }
      if (cz != lz && (alt < 0 || tz < ta)) alt = 2;
      if (alt < 0) return;
      k = alt;
    }
    if (k == 0) {
      cx += step[0];
      tx += t_delta[0];
    } else if (k == 1) {
      cy += step[1];
      ty += t_delta[1];
    } else {
      cz += step[2];
      tz += t_delta[2];
    }
    if (!visit(cx, cy, cz)) return;
  }
}

}  // namespace

const char* to_string(CellState s) {
  switch (s) {
    case CellState::kUnknown: return "unknown";
    case CellState::kFree: return "free";
    case CellState::kOccupied: return "occupied";
  }
  return "?";
}

void TraverseSegment(const Vec3& a, const Vec3& b, const Vec3& grid_origin, double resolution_m,
                     const std::function<bool(const Index3&)>& visit) {
  Dda(a, b, grid_origin, resolution_m, [&](int x, int y, int z) { return visit(Index3{x, y, z}); });
}

OccupancyMap::OccupancyMap(const Aabb& extent, const OccupancyMapOptions& options) : options_(options) {
  const double res = options_.resolution_m;
  for (int k = 0; k < 3; ++k) {
    const double lo = std::floor(extent.lo[k] / res) * res;
    const double hi = std::ceil(extent.hi[k] / res) * res;
    origin_[k] = lo;
    dims_[k] = std::max(1, static_cast<int>(std::lround((hi - lo) / res)));
  }
  const std::size_t n = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  log_odds_.assign(n, 0.0f);
  seen_.assign(n, 0);
  inflated_.assign(n, 0);
  mark_.assign(n, 0);
  scan_hits_.assign(n, 0);
  scan_misses_.assign(n, 0);
  l_hit_ = Logit(options_.p_hit);
  l_miss_ = Logit(options_.p_miss);
  l_min_ = Logit(options_.p_min);
  l_max_ = Logit(options_.p_max);
  // Slightly below the threshold: values are stored as float, so an exact hit of logit(p_occupied)
  // must still count as occupied.
  l_occ_ = Logit(options_.p_occupied) - 1e-6;
  const int r = static_cast<int>(std::ceil(options_.inflation_radius_m / res));
  const double r2 = std::pow(options_.inflation_radius_m / res, 2) + 1e-9;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x)
        if (x * x + y * y + z * z <= r2) kernel_.push_back({x, y, z});
  kernel_reach_ = r;
  for (const Index3& o : kernel_)
    kernel_flat_.push_back((static_cast<std::int64_t>(o[2]) * dims_[1] + o[1]) * dims_[0] + o[0]);
}

CellState OccupancyMap::state(const Index3& c) const {
  if (!in_map(c)) return CellState::kUnknown;
  const auto i = flat(c);
  if (!seen_[i]) return CellState::kUnknown;
  return log_odds_[i] >= l_occ_ ? CellState::kOccupied : CellState::kFree;
}

double OccupancyMap::log_odds(const Index3& c) const { return in_map(c) ? log_odds_[flat(c)] : 0.0; }

void OccupancyMap::inflate(const Index3& c, int delta) {
  const int r = kernel_reach_;
  if (c[0] >= r && c[1] >= r && c[2] >= r && c[0] + r < dims_[0] && c[1] + r < dims_[1] && c[2] + r < dims_[2]) {
    // The whole kernel lies in the map: no bounds test per offset.
    std::uint16_t* const base = inflated_.data() + flat(c);
    for (std::int64_t o : kernel_flat_) base[o] = static_cast<std::uint16_t>(static_cast<int>(base[o]) + delta);
    return;
  }
  for (const Index3& o : kernel_) {
    const Index3 n = {c[0] + o[0], c[1] + o[1], c[2] + o[2]};
    if (!in_map(n)) continue;
    auto& v = inflated_[flat(n)];
    v = static_cast<std::uint16_t>(static_cast<int>(v) + delta);
  }
}

void OccupancyMap::update(std::int64_t i, const Index3& c, double delta) {
  const bool was_occ = seen_[i] && log_odds_[i] >= l_occ_;
  seen_[i] = 1;
  log_odds_[i] = static_cast<float>(std::clamp(log_odds_[i] + delta, l_min_, l_max_));
  const bool is_occ = log_odds_[i] >= l_occ_;
  if (is_occ != was_occ) inflate(c, is_occ ? 1 : -1);
}

void OccupancyMap::touch(std::int64_t i, bool hit) {
  const std::uint32_t stamp = scan_id_ << 1;
  if ((mark_[i] | 1u) != (stamp | 1u)) {
    // First touch of this cell in this scan.
    mark_[i] = stamp;
    scan_hits_[i] = 0;
    scan_misses_[i] = 0;
    touched_.push_back(i);
  }
  auto& n = hit ? scan_hits_[i] : scan_misses_[i];
  if (n < std::numeric_limits<std::uint16_t>::max()) ++n;
}

void OccupancyMap::cast(const Vec3& a, const Vec3& b, bool mark_hit) {
  const Index3 end = index_of(b);
  // touch(i, false) inlined with the arrays and extents in locals: this is the innermost loop of a
  // scan (every cell of every ray), and the member call with its reloads was most of its cost.
  const std::uint32_t stamp = scan_id_ << 1;
  const unsigned nx = static_cast<unsigned>(dims_[0]), ny = static_cast<unsigned>(dims_[1]),
                 nz = static_cast<unsigned>(dims_[2]);
  std::uint32_t* const mark = mark_.data();
  std::uint16_t* const hits = scan_hits_.data();
  std::uint16_t* const misses = scan_misses_.data();
  // The walk is monotone per axis (the steps of Dda): once a cell is off the map on an axis the
  // walk moves away from or along, no later cell is in the map, and the rest of the ray (often
  // metres below or above the map's height range) changes nothing.
  const double res = options_.resolution_m;
  const Vec3 dir = (b - origin_) / res - (a - origin_) / res;
  const int sx = dir.x() > 0.0 ? 1 : dir.x() < 0.0 ? -1 : 0, sy = dir.y() > 0.0 ? 1 : dir.y() < 0.0 ? -1 : 0,
            sz = dir.z() > 0.0 ? 1 : dir.z() < 0.0 ? -1 : 0;
  Dda(a, b, origin_, res, [&](int x, int y, int z) {
    if (mark_hit && x == end[0] && y == end[1] && z == end[2]) return false;
    if (static_cast<unsigned>(x) >= nx || static_cast<unsigned>(y) >= ny || static_cast<unsigned>(z) >= nz) {
      const bool gone = (x < 0 && sx <= 0) || (x >= dims_[0] && sx >= 0) || (y < 0 && sy <= 0) ||
                        (y >= dims_[1] && sy >= 0) || (z < 0 && sz <= 0) || (z >= dims_[2] && sz >= 0);
      return !gone;
    }
    const std::int64_t i = (static_cast<std::int64_t>(z) * ny + y) * nx + x;
    if ((mark[i] | 1u) != (stamp | 1u)) {
      mark[i] = stamp;
      hits[i] = 0;
      misses[i] = 0;
      touched_.push_back(i);
    }
    if (misses[i] < std::numeric_limits<std::uint16_t>::max()) ++misses[i];
    return true;
  });
}

void OccupancyMap::integrate_scan(const Vec3& origin, const std::vector<Vec3>& hits,
                                  const std::vector<Vec3>& free_rays) {
  ++scan_id_;
  touched_.clear();
  const double range = options_.max_ray_range_m;
  for (const Vec3& h : hits) {
    if (!h.allFinite()) continue;
    const Vec3 d = h - origin;
    if (d.norm() <= range) {
      const Index3 c = index_of(h);
      if (in_map(c)) touch(flat(c), true);
      cast(origin, h, true);
    } else {
      // Beyond range: clear up to the range, no hit.
      cast(origin, origin + d * (range / d.norm()), false);
    }
  }
  for (const Vec3& e : free_rays) {
    if (!e.allFinite()) continue;
    const Vec3 d = e - origin;
    const double len = d.norm();
    cast(origin, len > range ? Vec3(origin + d * (range / len)) : e, false);
  }
  // One update per touched cell: hits win (a cell some ray ends in is never cleared by the scan).
  const std::uint32_t hit_stamp = (scan_id_ << 1) | 1u;
  for (std::int64_t i : touched_) {
    const int hit_n = scan_hits_[i], miss_n = scan_misses_[i];
    double delta = 0.0;
    if (hit_n > 0) delta = l_hit_ * (options_.weight_by_ray_count ? hit_n : 1);
    else delta = l_miss_ * (options_.weight_by_ray_count ? miss_n : 1);
    if (hit_n > 0) mark_[i] = hit_stamp;
    const auto z = i / (static_cast<std::int64_t>(dims_[0]) * dims_[1]);
    const auto rem = i - z * dims_[0] * dims_[1];
    update(i, {static_cast<int>(rem % dims_[0]), static_cast<int>(rem / dims_[0]), static_cast<int>(z)}, delta);
  }
  touched_.clear();
}

void OccupancyMap::clear_sphere(const Vec3& center, double radius_m) {
  const std::uint32_t miss_mark = scan_id_ << 1;
  const std::uint32_t hit_mark = miss_mark | 1u;
  const Index3 lo = index_of(center - Vec3::Constant(radius_m));
  const Index3 hi = index_of(center + Vec3::Constant(radius_m));
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const Index3 c = {x, y, z};
        if (!in_map(c) || (center_of(c) - center).norm() > radius_m) continue;
        const auto i = flat(c);
        if (mark_[i] == hit_mark || mark_[i] == miss_mark) continue;
        mark_[i] = miss_mark;
        update(i, c, l_miss_);
      }
}

std::vector<Vec3> OccupancyMap::occupied_centers(const Aabb& box) const {
  std::vector<Vec3> out;
  const Index3 lo = index_of(box.lo), hi = index_of(box.hi);
  const int x0 = std::max(0, lo[0]), x1 = std::min(dims_[0] - 1, hi[0]);
  for (int z = std::max(0, lo[2]); z <= std::min(dims_[2] - 1, hi[2]); ++z)
    for (int y = std::max(0, lo[1]); y <= std::min(dims_[1] - 1, hi[1]); ++y) {
      // One row of the box: contiguous cells.
      const std::int64_t row = flat({0, y, z});
      for (int x = x0; x <= x1; ++x) {
        const auto i = row + x;
        if (seen_[i] && log_odds_[i] >= l_occ_) out.push_back(center_of({x, y, z}));
      }
    }
  return out;
}

bool OccupancyMap::known_free(std::int64_t i) const { return seen_[i] && log_odds_[i] < l_occ_; }

bool OccupancyMap::between_free_beams(int x, int y, int z) const {
  // Gaps between lidar beams: an unknown cell with known-free cells within kBeamGapCells above
  // and below lies between two beams that both passed freely; it is not a frontier (3.16 degree
  // beam spacing leaves 0.33 m gaps at 6 m).
  const std::int64_t layer = static_cast<std::int64_t>(dims_[0]) * dims_[1];
  const std::int64_t i = flat({x, y, z});
  bool below = false, above = false;
  for (int dz = 1; dz <= kBeamGapCells && !below; ++dz) below = z - dz >= 0 && known_free(i - dz * layer);
  if (!below) return false;
  for (int dz = 1; dz <= kBeamGapCells && !above; ++dz) above = z + dz < dims_[2] && known_free(i + dz * layer);
  return above;
}

std::vector<Vec3> OccupancyMap::occupied_and_unknown_boundary_centers(const Aabb& box) const {
  std::vector<Vec3> out;
  const Index3 lo = index_of(box.lo), hi = index_of(box.hi);
  static constexpr int kN[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int z = std::max(0, lo[2]); z <= std::min(dims_[2] - 1, hi[2]); ++z)
    for (int y = std::max(0, lo[1]); y <= std::min(dims_[1] - 1, hi[1]); ++y)
      for (int x = std::max(0, lo[0]); x <= std::min(dims_[0] - 1, hi[0]); ++x) {
        const Index3 c = {x, y, z};
        const auto i = flat(c);
        if (seen_[i]) {
          if (log_odds_[i] >= l_occ_) out.push_back(center_of(c));
          continue;
        }
        if (between_free_beams(x, y, z)) continue;
        bool boundary = false;
        for (const auto& o : kN) {
          const Index3 n = {x + o[0], y + o[1], z + o[2]};
          if (!in_map(n) || seen_[flat(n)]) { boundary = true; break; }
        }
        if (boundary) out.push_back(center_of(c));
      }
  return out;
}

}  // namespace spot::super
