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
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>

#if defined(__unix__)
#include <sys/mman.h>
#endif

namespace spot::super {
namespace {

// Largest vertical gap between two free beams that is bridged [cells].
constexpr int kBeamGapCells = 4;

double Logit(double p) { return std::log(p / (1.0 - p)); }

// The start of a 3-D DDA walk over the cells of segment a-b (Amanatides and Woo) on the grid with
// lower corner grid_origin and cell edge res: a's and b's cells, the step per axis, the parameter of
// the first boundary crossing per axis and the parameter between crossings.
struct DdaStart {
  int cell[3], last[3], step[3];
  double t_max[3], t_delta[3];
  // The walk crosses exactly |last - cell| boundaries per axis; the count bounds the loop even
  // when rounding makes t_max disagree with floor() at the far end.
  int remaining;
};

DdaStart DdaSetup(const Vec3& a, const Vec3& b, const Vec3& grid_origin, double res) {
  DdaStart w;
  const Vec3 ga = (a - grid_origin) / res;
  const Vec3 gb = (b - grid_origin) / res;
  for (int k = 0; k < 3; ++k) {
    w.cell[k] = static_cast<int>(std::floor(ga[k]));
    w.last[k] = static_cast<int>(std::floor(gb[k]));
  }
  const Vec3 d = gb - ga;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 0.0) {
      w.step[k] = 1;
      w.t_max[k] = (w.cell[k] + 1.0 - ga[k]) / d[k];
      w.t_delta[k] = 1.0 / d[k];
    } else if (d[k] < 0.0) {
      w.step[k] = -1;
      w.t_max[k] = (ga[k] - w.cell[k]) / -d[k];
      w.t_delta[k] = -1.0 / d[k];
    } else {
      w.step[k] = 0;
      w.t_max[k] = std::numeric_limits<double>::infinity();
      w.t_delta[k] = std::numeric_limits<double>::infinity();
    }
  }
  w.remaining = std::abs(w.last[0] - w.cell[0]) + std::abs(w.last[1] - w.cell[1]) + std::abs(w.last[2] - w.cell[2]);
  return w;
}

// The axis with the smallest t_max among those that have not reached their last cell (the lowest
// axis on ties), -1 when none may step.
int AxisStillStepping(bool x, bool y, bool z, double tx, double ty, double tz) {
  int alt = -1;
  double ta = 0.0;
  if (x) {
    alt = 0;
    ta = tx;
  }
  if (y && (alt < 0 || ty < ta)) {
    alt = 1;
    ta = ty;
  }
  if (z && (alt < 0 || tz < ta)) alt = 2;
  return alt;
}

// The axis OccupancyMap::cast steps next, as Dda: the smallest t_max (the lowest axis on ties),
// where an axis at its last cell has t_max = +inf; when that axis has nonetheless reached its last
// cell (every t_max left is +inf), Dda's fallback. -1 when no axis may step.
inline int CastAxis(int cx, int cy, int cz, int lx, int ly, int lz, double tx, double ty, double tz) {
  int k;
  if (ty < tx) k = tz < ty ? 2 : 1;
  else k = tz < tx ? 2 : 0;
  if ((k == 0 && cx == lx) || (k == 1 && cy == ly) || (k == 2 && cz == lz))
    k = AxisStillStepping(cx != lx, cy != ly, cz != lz, tx, ty, tz);
  return k;
}

// 3-D DDA over the cells of segment a-b. visit(x, y, z) -> false stops. The reference walk
// (TraverseSegment); OccupancyMap::cast walks the same cells in the same order with its own loop.
// The walk state is held in scalars (not arrays indexed by the axis) so that it stays in registers.
template <typename Visit>
void Dda(const Vec3& a, const Vec3& b, const Vec3& grid_origin, double res, Visit&& visit) {
  const DdaStart w = DdaSetup(a, b, grid_origin, res);
  int remaining = w.remaining;
  int cx = w.cell[0], cy = w.cell[1], cz = w.cell[2];
  const int lx = w.last[0], ly = w.last[1], lz = w.last[2];
  double tx = w.t_max[0], ty = w.t_max[1], tz = w.t_max[2];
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
      k = AxisStillStepping(cx != lx, cy != ly, cz != lz, tx, ty, tz);
      if (k < 0) return;
    }
    if (k == 0) {
      cx += w.step[0];
      tx += w.t_delta[0];
    } else if (k == 1) {
      cy += w.step[1];
      ty += w.t_delta[1];
    } else {
      cz += w.step[2];
      tz += w.t_delta[2];
    }
    if (!visit(cx, cy, cz)) return;
  }
}

// True when the eight bytes at p all equal v.
bool EightBytesAre(const std::uint8_t* p, std::uint8_t v) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w == 0x0101010101010101ull * v;
}

// True when the eight counters at p are all 0.
bool NoneInflated(const std::uint16_t* p) {
  std::uint64_t w[2];
  std::memcpy(w, p, sizeof w);
  return (w[0] | w[1]) == 0;
}

// Arrays of at least this many bytes are mapped pages (zeroed on first touch, returned on free);
// smaller ones come from calloc. Under AddressSanitizer every array comes from calloc, which it
// tracks (it does not check accesses to pages mapped by hand).
#if defined(__SANITIZE_ADDRESS__)
#define SPOT_ZEROED_ARRAY_CALLOC_ONLY 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SPOT_ZEROED_ARRAY_CALLOC_ONLY 1
#endif
#endif
#if defined(SPOT_ZEROED_ARRAY_CALLOC_ONLY)
constexpr std::size_t kMappedBytes = std::numeric_limits<std::size_t>::max();
#else
constexpr std::size_t kMappedBytes = std::size_t{1} << 20;
#endif

}  // namespace

template <typename T>
ZeroedArray<T>::ZeroedArray(std::size_t n) : n_(n) {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  const std::size_t bytes = std::max<std::size_t>(1, n * sizeof(T));
  void* p = nullptr;
#if defined(__unix__)
  if (bytes >= kMappedBytes) {
    p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
    madvise(p, bytes, MADV_HUGEPAGE);  // a hint: without huge pages the array is the same
#endif
  }
#endif
  if (!p) {
    p = std::calloc(bytes, 1);
    if (!p) throw std::bad_alloc();
  }
  data_ = static_cast<T*>(p);
}

template <typename T>
ZeroedArray<T>::~ZeroedArray() {
  if (!data_) return;
  const std::size_t bytes = std::max<std::size_t>(1, n_ * sizeof(T));
#if defined(__unix__)
  if (bytes >= kMappedBytes) {
    munmap(data_, bytes);
    return;
  }
#endif
  std::free(data_);
}

template class ZeroedArray<float>;
template class ZeroedArray<std::uint8_t>;
template class ZeroedArray<std::uint16_t>;
template class ZeroedArray<OccupancyMap::ScanCell>;  // explicit instantiations skip access checks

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
  log_odds_ = ZeroedArray<float>(n);
  seen_ = ZeroedArray<std::uint8_t>(n);
  inflated_ = ZeroedArray<std::uint16_t>(n);
  scan_ = ZeroedArray<ScanCell>(n);
  boundary_verdict_ = ZeroedArray<std::uint8_t>(n);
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

Index3 OccupancyMap::cell_of(std::int64_t i) const {
  const auto z = i / (static_cast<std::int64_t>(dims_[0]) * dims_[1]);
  const auto rem = i - z * dims_[0] * dims_[1];
  return {static_cast<int>(rem % dims_[0]), static_cast<int>(rem / dims_[0]), static_cast<int>(z)};
}

void OccupancyMap::update(std::int64_t i, double delta) {
  const bool was_occ = seen_[i] && log_odds_[i] >= l_occ_;
  seen_[i] = 1;
  log_odds_[i] = static_cast<float>(std::clamp(log_odds_[i] + delta, l_min_, l_max_));
  const bool is_occ = log_odds_[i] >= l_occ_;
  // The cell's coordinates (integer divisions) only for the few updates that change occupancy.
  if (is_occ != was_occ) inflate(cell_of(i), is_occ ? 1 : -1);
}

void OccupancyMap::touch(std::int64_t i, bool hit) {
  const std::uint32_t stamp = scan_id_ << 1;
  ScanCell& cell = scan_[i];
  if ((cell.mark | 1u) != (stamp | 1u)) {
    // First touch of this cell in this scan.
    cell.mark = stamp;
    cell.hits = 0;
    cell.misses = 0;
    touched_.push_back(i);
  }
  auto& n = hit ? cell.hits : cell.misses;
  if (n < std::numeric_limits<std::uint16_t>::max()) ++n;
}

void OccupancyMap::cast(const Vec3& a, const Vec3& b, bool mark_hit) {
  // The cells and their order are Dda's (test OccupancyMap.CastCountsTheCellsOfTheReferenceWalk);
  // this loop is the innermost of a scan (every cell of every ray, 12 % of a super-5 replay), so it
  // differs from Dda in three ways that change no cell:
  // * an axis that has reached its last cell gets t_max = +inf, so the smallest t_max is that of an
  //   axis that may still step (Dda's fallback search runs only when every t_max left is +inf);
  // * the cell's flat index moves with the walk (one add per step, no multiplications);
  // * a hit ray stops before b's cell by the count of steps left: the walk reaches its last cell
  //   only at its last step (every step moves one axis toward its last cell), so when b's cell as
  //   index_of() rounds it is the walk's last cell, "stop at b's cell" is "skip the last step";
  //   when the two roundings disagree (rare) the cell is compared at every step as before.
  const Index3 end = index_of(b);
  const DdaStart w = DdaSetup(a, b, origin_, options_.resolution_m);
  const bool skip_last = mark_hit && end[0] == w.last[0] && end[1] == w.last[1] && end[2] == w.last[2];
  const bool check_end = mark_hit && !skip_last;
  const std::uint32_t stamp = scan_id_ << 1;
  const unsigned nx = static_cast<unsigned>(dims_[0]), ny = static_cast<unsigned>(dims_[1]),
                 nz = static_cast<unsigned>(dims_[2]);
  ScanCell* const scan = scan_.data();
  const int sx = w.step[0], sy = w.step[1], sz = w.step[2];
  const std::int64_t di_x = sx, di_y = static_cast<std::int64_t>(sy) * nx,
                     di_z = static_cast<std::int64_t>(sz) * nx * ny;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int cx = w.cell[0], cy = w.cell[1], cz = w.cell[2];
  const int lx = w.last[0], ly = w.last[1], lz = w.last[2];
  double tx = cx == lx ? kInf : w.t_max[0], ty = cy == ly ? kInf : w.t_max[1], tz = cz == lz ? kInf : w.t_max[2];
  // Meaningful only while the cell is in the map.
  std::int64_t i = (static_cast<std::int64_t>(cz) * ny + cy) * nx + cx;
  // One pass-through of the current cell; false ends the ray. The walk is monotone per axis (the
  // steps of Dda): once a cell is off the map on an axis the walk moves away from or along, no
  // later cell is in the map, and the rest of the ray (often metres below or above the map's height
  // range) changes nothing.
  // A pass-through of in-map cell j.
  auto pass = [&](std::int64_t j) {
    ScanCell& cell = scan[j];
    if ((cell.mark | 1u) != (stamp | 1u)) {
      cell.mark = stamp;
      cell.hits = 0;
      cell.misses = 0;
      touched_.push_back(j);
    }
    if (cell.misses < std::numeric_limits<std::uint16_t>::max()) ++cell.misses;
  };
  auto visit = [&]() -> bool {
    if (check_end && cx == end[0] && cy == end[1] && cz == end[2]) return false;
    if (static_cast<unsigned>(cx) >= nx || static_cast<unsigned>(cy) >= ny || static_cast<unsigned>(cz) >= nz) {
      const bool gone = (cx < 0 && sx <= 0) || (cx >= dims_[0] && sx >= 0) || (cy < 0 && sy <= 0) ||
                        (cy >= dims_[1] && sy >= 0) || (cz < 0 && sz <= 0) || (cz >= dims_[2] && sz >= 0);
      return !gone;
    }
    pass(i);
    return true;
  };
  int remaining = w.remaining;
  if (remaining == 0 && skip_last) return;
  if (!check_end && static_cast<unsigned>(cx) < nx && static_cast<unsigned>(cy) < ny && static_cast<unsigned>(cz) < nz) {
    // The usual ray (from the vehicle, which is in the map): the same walk with two tests fewer per
    // cell. The walk is in the map until a step takes the stepped axis off it, which ends the ray
    // (visit's `gone`: the axis moves away), so only that axis is tested; no end cell to compare;
    // and the steps are counted (the last one, when skipped, is not taken: nothing follows it).
    // cast's instructions 695 -> 502 M in BM_Replay/super_5.
    visit();
    for (int steps = skip_last ? remaining - 1 : remaining; steps > 0; --steps) {
      const int k = CastAxis(cx, cy, cz, lx, ly, lz, tx, ty, tz);
      if (k < 0) return;
      if (k == 0) {
        cx += sx;
        if (static_cast<unsigned>(cx) >= nx) return;
        i += di_x;
        tx = cx == lx ? kInf : tx + w.t_delta[0];
      } else if (k == 1) {
        cy += sy;
        if (static_cast<unsigned>(cy) >= ny) return;
        i += di_y;
        ty = cy == ly ? kInf : ty + w.t_delta[1];
      } else {
        cz += sz;
        if (static_cast<unsigned>(cz) >= nz) return;
        i += di_z;
        tz = cz == lz ? kInf : tz + w.t_delta[2];
      }
      pass(i);
    }
    return;
  }
  if (!visit()) return;
  while (remaining-- > 0) {
    const int k = CastAxis(cx, cy, cz, lx, ly, lz, tx, ty, tz);
    if (k < 0) return;
    if (k == 0) {
      cx += sx;
      i += di_x;
      tx = cx == lx ? kInf : tx + w.t_delta[0];
    } else if (k == 1) {
      cy += sy;
      i += di_y;
      ty = cy == ly ? kInf : ty + w.t_delta[1];
    } else {
      cz += sz;
      i += di_z;
      tz = cz == lz ? kInf : tz + w.t_delta[2];
    }
    if (remaining == 0 && skip_last) return;
    if (!visit()) return;
  }
}

void OccupancyMap::forget_boundary_verdicts() {
  for (std::int64_t i : boundary_verdict_cells_) boundary_verdict_[i] = 0;
  boundary_verdict_cells_.clear();
}

void OccupancyMap::integrate_scan(const Vec3& origin, const std::vector<Vec3>& hits,
                                  const std::vector<Vec3>& free_rays) {
  forget_boundary_verdicts();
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
    const int hit_n = scan_[i].hits, miss_n = scan_[i].misses;
    double delta = 0.0;
    if (hit_n > 0) delta = l_hit_ * (options_.weight_by_ray_count ? hit_n : 1);
    else delta = l_miss_ * (options_.weight_by_ray_count ? miss_n : 1);
    if (hit_n > 0) scan_[i].mark = hit_stamp;
    update(i, delta);
  }
  touched_.clear();
}

void OccupancyMap::clear_sphere(const Vec3& center, double radius_m) {
  forget_boundary_verdicts();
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
        if (scan_[i].mark == hit_mark || scan_[i].mark == miss_mark) continue;
        scan_[i].mark = miss_mark;
        update(i, l_miss_);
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
        // Eight cells without an occupied cell within the inflation radius (an occupied cell
        // counts itself) hold no occupied cell: skipped at once (occupied_centers 77 -> 32 M Ir in BM_Replay/super_5).
        if (x + 8 <= x1 + 1 && NoneInflated(inflated_.data() + i)) {
          x += 7;
          continue;
        }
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

bool OccupancyMap::occupied_or_unknown_boundary(int x, int y, int z, std::int64_t i) const {
  if (seen_[i]) return log_odds_[i] >= l_occ_;
  if (between_free_beams(x, y, z)) return false;
  static constexpr int kN[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& o : kN) {
    const Index3 n = {x + o[0], y + o[1], z + o[2]};
    if (!in_map(n) || seen_[flat(n)]) return true;
  }
  return false;
}

std::vector<Vec3> OccupancyMap::occupied_and_unknown_boundary_centers(const Aabb& box) const {
  std::vector<Vec3> out;
  const Index3 lo = index_of(box.lo), hi = index_of(box.hi);
  const int x0 = std::max(0, lo[0]), x1 = std::min(dims_[0] - 1, hi[0]);
  for (int z = std::max(0, lo[2]); z <= std::min(dims_[2] - 1, hi[2]); ++z)
    for (int y = std::max(0, lo[1]); y <= std::min(dims_[1] - 1, hi[1]); ++y) {
      const std::int64_t row = flat({0, y, z});
      for (int x = x0; x <= x1; ++x) {
        const std::int64_t i = row + x;
        // Eight cells already judged "not reported" (the common case: the boxes of a cycle overlap)
        // are skipped at once.
        if (x + 8 <= x1 + 1 && EightBytesAre(boundary_verdict_.data() + i, 1)) {
          x += 7;
          continue;
        }
        std::uint8_t& verdict = boundary_verdict_[i];
        if (verdict == 0) {
          verdict = occupied_or_unknown_boundary(x, y, z, i) ? 2 : 1;
          boundary_verdict_cells_.push_back(i);
        }
        if (verdict == 2) out.push_back(center_of({x, y, z}));
      }
    }
  return out;
}

}  // namespace spot::super
