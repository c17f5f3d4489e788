// CIRI plane generation. Each round takes the nearest remaining point in the ellipsoid metric, makes
// its plane and drops the points beyond it, until none remains: the planes of the definition (every
// point sorted by distance, kept unless an earlier plane dropped it), found without the sort. A
// point is dropped only when its whole robot-radius sphere lies beyond a plane (n.p - d >= r); that
// is what makes the clearance guarantee of ciri.hpp exact.
#include "spot/corridor/ciri.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace spot {
namespace {

// Closest point to p on segment a-b.
Vec3 ClosestOnSegment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + s * ab;
}

// Initial ellipsoid around a-b: long semi-axis |ab|/2 + r along ab, the two others as large as
// possible (at most the long one) with no point strictly inside.
Ellipsoid SeedEllipsoid(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, double r) {
  Ellipsoid e;
  e.center = 0.5 * (a + b);
  const double len = (b - a).norm();
  Vec3 axis = len > 1e-12 ? Vec3((b - a) / len) : Vec3::UnitX();
  // Orthonormal frame [axis, u, w].
  Vec3 u = axis.cross(std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized();
  Vec3 w = axis.cross(u);
  const double long_r = 0.5 * len + r;
  double short_r = long_r;
  for (const Vec3& p : points) {
    const Vec3 d = p - e.center;
    const double x = d.dot(axis);
    if (std::abs(x) >= long_r) continue;
    const double rho = std::sqrt(std::max(0.0, d.squaredNorm() - x * x));
    // The divisor is in [0, 1] (1 - a non-negative ratio, rounded), so the quotient is >= rho
    // (inf or NaN when it is 0, which std::min ignores as well): rho >= short_r leaves short_r.
    if (rho >= short_r) continue;
    short_r = std::min(short_r, rho / std::sqrt(1.0 - (x * x) / (long_r * long_r)));
  }
  short_r = std::max(short_r, 1e-3);
  Mat3 frame;
  frame << axis, u, w;
  const Mat3 shape = frame * Vec3(long_r * long_r, short_r * short_r, short_r * short_r).asDiagonal() *
                     frame.transpose();
  e.L = shape.llt().matrixL();
  return e;
}

// Blocks of consecutive points with their bounding boxes, made once per polytope (the points do not
// change between rounds). A plane drops a block's points all at once, or keeps them all, when the
// box lies beyond it or before it by more than kBlockMarginM; only the straddling blocks are tested
// point by point. kBlockMarginM (1e-7 m) is far above the rounding of n.p - d (about 1e-13 m at
// the arena's coordinates), so a decided block gets exactly the point-by-point answer.
struct PointBlocks {
  static constexpr int kSize = 32;
  static constexpr double kBlockMarginM = 1e-7;
  std::vector<Vec3> lo, hi;
  Vec3 all_lo = Vec3::Zero(), all_hi = Vec3::Zero();  // box of every point
  explicit PointBlocks(const std::vector<Vec3>& points) {
    const int n = static_cast<int>(points.size());
    for (int s = 0; s < n; s += kSize) {
      Vec3 l = points[s], h = points[s];
      for (int i = s + 1; i < std::min(n, s + kSize); ++i) {
        l = l.cwiseMin(points[i]);
        h = h.cwiseMax(points[i]);
      }
      lo.push_back(l);
      hi.push_back(h);
      all_lo = s == 0 ? l : Vec3(all_lo.cwiseMin(l));
      all_hi = s == 0 ? h : Vec3(all_hi.cwiseMax(h));
    }
  }
  // Lowest and highest normal.p over block k's box.
  std::pair<double, double> range(int k, const Vec3& normal) const {
    double mn = 0.0, mx = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double u = normal[a] * lo[k][a], v = normal[a] * hi[k][a];
      mn += std::min(u, v);
      mx += std::max(u, v);
    }
    return {mn, mx};
  }
};

// Bit q: point q of a block remains.
using BlockMask = std::uint64_t;

// Work arrays of the plane pass, allocated once per polytope and reused by every round. local and
// dist are written before they are read (a block's entries when the block is evaluated), so they
// are left uninitialised.
struct PlaneScratch {
  std::unique_ptr<Vec3[]> local;
  std::unique_ptr<double[]> dist;
  std::vector<BlockMask> mask;         // block k's remaining points: bit q is point k * kSize + q
  std::vector<int> best;               // an evaluated block's nearest remaining point, -1: not evaluated
  std::vector<int> live;               // blocks with remaining points
  std::vector<int> evaluated;          // evaluated blocks (some may have emptied since)
  std::vector<std::uint64_t> pending;  // blocks by distance lower bound (OrderKey), ascending
  PlaneScratch(int n, int nb)
      : local(new Vec3[static_cast<std::size_t>(n)]), dist(new double[static_cast<std::size_t>(n)]),
        mask(static_cast<std::size_t>(nb)), best(static_cast<std::size_t>(nb)) {
    live.reserve(static_cast<std::size_t>(nb));
    evaluated.reserve(static_cast<std::size_t>(nb));
    pending.reserve(static_cast<std::size_t>(nb));
  }
};

// Sort key of block k with distance lower bound lb >= 0: lb's bits with the low index_bits cleared
// (rounding lb toward zero keeps it a lower bound; the bits of a non-negative double order as the
// double does), block index in the low bits.
std::uint64_t OrderKey(double lb, int k, int index_bits) {
  std::uint64_t bits;
  std::memcpy(&bits, &lb, sizeof bits);
  return (bits >> index_bits << index_bits) | static_cast<std::uint64_t>(k);
}

// The (rounded) lower bound of a sort key.
double KeyBound(std::uint64_t key, int index_bits) {
  key = key >> index_bits << index_bits;
  double lb;
  std::memcpy(&lb, &key, sizeof lb);
  return lb;
}

// True when no ellipsoid distance of a point in the box [lo, hi] can overflow or be NaN: the forward
// substitution's |y_i| <= (X + sum_j<i |L_ij| |y_j|) / |L_ii|, with X the largest |p - c| coordinate,
// stays below 1e150, so every product, sum and square stays finite.
bool DistancesStayFinite(const Mat3& lower, const Vec3& center, const Vec3& lo, const Vec3& hi) {
  if (!center.allFinite() || !lower.allFinite()) return false;
  const double x = std::max((lo - center).cwiseAbs().maxCoeff(), (hi - center).cwiseAbs().maxCoeff());
  if (!(x <= 1e100)) return false;
  double y[3];
  for (int i = 0; i < 3; ++i) {
    double s = x;
    for (int j = 0; j < i; ++j) s += std::abs(lower(i, j)) * y[j];
    y[i] = s / std::abs(lower(i, i));
    if (!(y[i] <= 1e150)) return false;
  }
  return true;
}

// One round: box faces plus one tangent plane per remaining point, nearest first.
HPolytope GeneratePlanes(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, const PointBlocks& blocks,
                         const Aabb& box, const Ellipsoid& ell, double r, PlaneScratch& scratch) {
  const int n = static_cast<int>(points.size());
  // Nearest first, each point either dropped by a plane of a nearer one (farther than r beyond it)
  // or turned into a plane. Done as "take the nearest remaining point, make its plane, drop every
  // remaining point beyond it": the remaining points are never dropped by an earlier plane, so the
  // nearest of them is the next point the sorted pass would keep, and a point dropped here is one
  // that pass drops (the plane comes from a nearer point). Same planes in the same order, with the
  // same expressions; ties by index as in the sort. The sort of every point (std::sort with an
  // indirect comparator) was a third of a 30-obstacle Initial cycle. The remaining points are kept
  // per block (a bit mask, in index order) with each block's nearest (ties: lowest index); a plane
  // visits the live blocks, and the points only of the blocks it straddles: at 30 obstacles a
  // polytope's window holds up to 20 000 points and a round about 10 planes, so the pass over every
  // remaining point per plane was 40 % of a paper trial's worst planning call.
  //
  // Lazy distances. Most blocks are dropped whole by the first planes without their points'
  // distances ever mattering, so a block's points get local = L^-1 (p - c) and dist = |local|^2
  // (the same expressions, hence the same doubles) only when the block is evaluated, and a block is
  // evaluated only when it could hold the nearest remaining point: when its lower bound lb_k is <=
  // the distance of the nearest point of the evaluated blocks (<=, not <: a tie goes to the lower
  // index, which may be in block k). Every unevaluated block's points are then strictly farther
  // than that candidate, so it is the nearest remaining point, ties to the lowest index, as before;
  // the drops do not need distances and are the same as before. The candidates' distances never
  // decrease (the remaining set only shrinks), so the blocks are sorted once per round by lb_k and
  // taken in that order. Only the chosen point's local is read (its normal), and only after its
  // block was evaluated.
  // The bound. x = fl(p - c) lies in [xl, xh] = [fl(lo - c), fl(hi - c)] (rounding is monotone).
  // With M the computed L^-1 (a forward substitution per column), row i of M x lies in the interval
  // [lo_i, hi_i] summed over the box, and gap_i = max(0, lo_i, -hi_i) - slack. The exact L^-1 x
  // differs from M x by at most |L^-1 - M| X <= 3u |L^-1| |L| |M| X (Higham, Thm 8.5; X_j =
  // max(|xl_j|, |xh_j|)), i.e. by 3u skeel max_l (|M| X)_l with skeel = max row sum of |M| |L|
  // <= 1e6: below 4e-10 max_l (|M| X)_l, and slack = 1e-6 max_l (|M| X)_l covers it and the interval
  // sums' rounding, so |L^-1 x|^2 >= sum gap_i^2. The computed local y solves (L + dL) y = x with
  // |dL| <= 3u |L|, so |y - L^-1 x| <= 3u sqrt(3) skeel |y| < 6e-10 |y|, and dist >= |y|^2 (1 - 3u):
  // dist >= sum gap_i^2 (1 - 1.3e-9), which lb_k = sum gap_i^2 (1 - 1e-6) stays below after its own
  // rounding (and OrderKey rounds it down). Bounds below 1e-200 (where underflow could matter) are
  // taken as 0. The ellipsoid-frame interval is what makes lb tight: over BM_Replay/spot's rounds
  // it has 13 % of the points evaluated, the Euclidean distance to the box over the largest
  // semi-axis 74 % (no gain then), an exact per-block minimum 1.2 %.
  // When skeel > 1e6, L^-1 is not finite, or a distance could overflow or be NaN
  // (DistancesStayFinite), every block is evaluated up front and scanned in ascending order: the
  // former pass exactly (NaN included; "nearer" is then the former strict "<").
  // Measured (callgrind, the Initial call of BM_Replay/spot): BuildPolytope 45.4 M -> 37.2 M
  // instructions, the call 97.5 M -> 89.3 M (the per-round zeroing of dist and of an index list,
  // 2.3 M of rep stosb, went too); blocks of 32 points instead of 16 are 1.6 M of that (fewer block
  // visits per plane; 24 to 48 measure about the same).
  constexpr int kSize = PointBlocks::kSize;
  const int nb = static_cast<int>(blocks.lo.size());
  Vec3* const local = scratch.local.get();
  double* const dist = scratch.dist.get();
  std::vector<BlockMask>& mask = scratch.mask;
  std::vector<int>& best = scratch.best;
  std::vector<int>& live = scratch.live;
  std::vector<int>& evaluated = scratch.evaluated;
  std::vector<std::uint64_t>& pending = scratch.pending;
  // (dist, index) lexicographic: the strict "<" of an ascending scan, and a total order without NaN.
  auto nearer = [&](int i, int j) { return dist[i] < dist[j] || (dist[i] == dist[j] && i < j); };
  auto refresh = [&](int k) {  // the nearest of an evaluated block
    best[k] = -1;
    for (BlockMask m = mask[k]; m != 0; m &= m - 1) {
      const int i = k * kSize + __builtin_ctzll(m);
      if (best[k] < 0 || dist[i] < dist[best[k]]) best[k] = i;
    }
  };
  // local = L^-1 (p - c) by forward substitution and dist = |local|^2, two points at a time in
  // SSE2 lanes with Eigen's operations in its order (y0 = x0 / L00, y1 = (x1 - L10 y0) / L11,
  // y2 = (x2 - (L20 y0 + L21 y1)) / L22; (y0^2 + y1^2) + y2^2): the same doubles as
  // L.triangularView<Lower>().solve(p - c) and squaredNorm() (2 million random cases compared
  // outside the project; here the chosen points' normals come from local, so the Ciri tests against
  // SortedPassPlanes, which uses Eigen's solve, and the recorded hash check it bit for bit). The
  // three dependent divisions per point were the plane pass's largest stall in perf's samples.
  const double l00 = ell.L(0, 0), l10 = ell.L(1, 0), l11 = ell.L(1, 1), l20 = ell.L(2, 0), l21 = ell.L(2, 1),
               l22 = ell.L(2, 2);
  const Vec3 centre = ell.center;
  auto evaluate = [&](int k) {
    BlockMask m = mask[k];
#ifdef __SSE2__
    const __m128d L00 = _mm_set1_pd(l00), L10 = _mm_set1_pd(l10), L11 = _mm_set1_pd(l11), L20 = _mm_set1_pd(l20),
                  L21 = _mm_set1_pd(l21), L22 = _mm_set1_pd(l22);
    const __m128d cx = _mm_set1_pd(centre.x()), cy = _mm_set1_pd(centre.y()), cz = _mm_set1_pd(centre.z());
    while (m != 0 && (m & (m - 1)) != 0) {
      const int i = k * kSize + __builtin_ctzll(m);
      m &= m - 1;
      const int j = k * kSize + __builtin_ctzll(m);
      m &= m - 1;
      const Vec3& pi = points[i];
      const Vec3& pj = points[j];
      const __m128d x0 = _mm_sub_pd(_mm_set_pd(pj.x(), pi.x()), cx);
      const __m128d x1 = _mm_sub_pd(_mm_set_pd(pj.y(), pi.y()), cy);
      const __m128d x2 = _mm_sub_pd(_mm_set_pd(pj.z(), pi.z()), cz);
      const __m128d y0 = _mm_div_pd(x0, L00);
      const __m128d y1 = _mm_div_pd(_mm_sub_pd(x1, _mm_mul_pd(L10, y0)), L11);
      const __m128d y2 = _mm_div_pd(_mm_sub_pd(x2, _mm_add_pd(_mm_mul_pd(L20, y0), _mm_mul_pd(L21, y1))), L22);
      const __m128d d = _mm_add_pd(_mm_add_pd(_mm_mul_pd(y0, y0), _mm_mul_pd(y1, y1)), _mm_mul_pd(y2, y2));
      alignas(16) double a0[2], a1[2], a2[2], ad[2];
      _mm_store_pd(a0, y0);
      _mm_store_pd(a1, y1);
      _mm_store_pd(a2, y2);
      _mm_store_pd(ad, d);
      local[i] = Vec3(a0[0], a1[0], a2[0]);
      local[j] = Vec3(a0[1], a1[1], a2[1]);
      dist[i] = ad[0];
      dist[j] = ad[1];
    }
#endif
    for (; m != 0; m &= m - 1) {
      const int i = k * kSize + __builtin_ctzll(m);
      const Vec3 x = points[i] - centre;
      const double y0 = x.x() / l00;
      const double y1 = (x.y() - l10 * y0) / l11;
      const double y2 = (x.z() - (l20 * y0 + l21 * y1)) / l22;
      local[i] = Vec3(y0, y1, y2);
      dist[i] = (y0 * y0 + y1 * y1) + y2 * y2;
    }
    refresh(k);
    evaluated.push_back(k);
  };
  live.clear();
  evaluated.clear();
  pending.clear();
  static_assert(kSize < 64, "a block's points are bits of a 64-bit mask");
  for (int k = 0; k < nb; ++k) {
    mask[k] = (BlockMask{1} << kSize) - 1;
    best[k] = -1;  // not evaluated
    live.push_back(k);
  }
  if (n % kSize != 0) mask[nb - 1] = (BlockMask{1} << (n % kSize)) - 1;
  const Mat3 lower = ell.L.triangularView<Eigen::Lower>();
  const Mat3 inv = lower.triangularView<Eigen::Lower>().solve(Mat3::Identity());
  const double skeel = (inv.cwiseAbs() * lower.cwiseAbs()).rowwise().sum().maxCoeff();
  int index_bits = 1;
  while ((1 << index_bits) < nb) ++index_bits;
  const bool lazy =
      inv.allFinite() && skeel <= 1e6 && DistancesStayFinite(lower, ell.center, blocks.all_lo, blocks.all_hi);
  if (lazy) {
    const Mat3 inv_abs = inv.cwiseAbs();
    for (int k = 0; k < nb; ++k) {
      const Vec3 xl = blocks.lo[k] - ell.center, xh = blocks.hi[k] - ell.center;
      const Vec3 x_abs = xl.cwiseAbs().cwiseMax(xh.cwiseAbs());
      const double slack = 1e-6 * (inv_abs * x_abs).maxCoeff();
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) {
        double lo = 0.0, hi = 0.0;  // range of row i of inv over the box
        for (int j = 0; j <= i; ++j) {
          const double u = inv(i, j) * xl[j], v = inv(i, j) * xh[j];
          lo += std::min(u, v);
          hi += std::max(u, v);
        }
        const double gap = std::max(0.0, std::max(lo, -hi) - slack);
        sum += gap * gap;
      }
      double lb = sum * (1.0 - 1e-6);
      if (!(lb >= 1e-200)) lb = 0.0;
      pending.push_back(OrderKey(lb, k, index_bits));
    }
    std::sort(pending.begin(), pending.end());
  } else {
    for (int k = 0; k < nb; ++k) evaluate(k);
  }
  std::size_t next = 0;  // pending[next, end) are not evaluated yet
  std::vector<Vec3> normals;
  std::vector<double> offsets;
  while (!live.empty()) {
    int idx = -1;
    std::size_t kept_eval = 0;
    for (const int k : evaluated) {  // ascending when every block was evaluated up front
      if (mask[k] == 0) continue;
      evaluated[kept_eval++] = k;
      if (idx < 0 || nearer(best[k], idx)) idx = best[k];
    }
    evaluated.resize(kept_eval);
    for (; next < pending.size() && (idx < 0 || KeyBound(pending[next], index_bits) <= dist[idx]); ++next) {
      const int k = static_cast<int>(pending[next] & ((std::uint64_t{1} << index_bits) - 1));
      if (mask[k] == 0) continue;
      evaluate(k);
      if (idx < 0 || nearer(best[k], idx)) idx = best[k];
    }
    if (idx < 0) break;
    const Vec3& p = points[idx];
    // Ellipsoid-tangent normal at p: L^{-T} L^{-1} (p - c).
    Vec3 normal = ell.L.transpose().triangularView<Eigen::Upper>().solve(local[idx]);
    double nn = normal.norm();
    bool use_fallback = !(nn > 1e-12);
    double offset = 0.0;
    if (!use_fallback) {
      normal /= nn;
      offset = normal.dot(p) - r;
      use_fallback = normal.dot(a) > offset || normal.dot(b) > offset;
    }
    if (use_fallback) {
      // Tangent to the sphere at its point closest to the segment: keeps the whole segment inside.
      const Vec3 c = ClosestOnSegment(a, b, p);
      normal = (p - c).normalized();
      offset = normal.dot(p) - r;
    }
    normals.push_back(normal);
    offsets.push_back(offset);
    // Drop the points beyond the new plane (idx itself goes) and refresh the evaluated blocks'
    // nearest when it went; the emptied blocks leave the live list.
    const int idx_block = idx / kSize;
    std::size_t kept_live = 0;
    for (const int k : live) {
      const auto [mn, mx] = blocks.range(k, normal);
      if (mn - offset >= r + PointBlocks::kBlockMarginM) {  // every point beyond: all dropped
        mask[k] = 0;
        continue;
      }
      live[kept_live++] = k;
      if (mx - offset < r - PointBlocks::kBlockMarginM && k != idx_block) continue;  // none dropped
      const BlockMask before = k == idx_block ? mask[k] & ~(BlockMask{1} << (idx - k * kSize)) : mask[k];
      BlockMask keep = before;
      for (BlockMask m = before; m != 0; m &= m - 1) {
        const int q = __builtin_ctzll(m);
        if (normal.dot(points[k * kSize + q]) - offset >= r) keep &= ~(BlockMask{1} << q);
      }
      const bool changed = keep != mask[k];
      mask[k] = keep;
      if (keep == 0) {
        --kept_live;
      } else if (changed && best[k] >= 0 && (!lazy || !(keep >> (best[k] - k * kSize) & 1u))) {
        refresh(k);  // an evaluated block lost its nearest (eager: lost points, as before)
      }
    }
    live.resize(kept_live);
  }
  // The box faces, then the planes: A and b sized once (add_halfspace reallocates per face).
  HPolytope poly = HPolytope::FromAabb(box);
  const int faces = poly.num_faces();
  poly.A.conservativeResize(faces + static_cast<int>(normals.size()), 3);
  poly.b.conservativeResize(faces + static_cast<int>(normals.size()));
  for (size_t k = 0; k < normals.size(); ++k) {
    poly.A.row(faces + static_cast<int>(k)) = normals[k].transpose();
    poly.b(faces + static_cast<int>(k)) = offsets[k];
  }
  return poly;
}

}  // namespace

// SPOT's and SUPER's seed ellipsoid (ciri.hpp), as their CIRI::findEllipsoid computes it.
Ellipsoid SupersSeedEllipsoid(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, double robot_r) {
  Ellipsoid e;
  e.center = 0.5 * (a + b);
  if (!((a - b).norm() > 0.1)) {
    e.L = Mat3::Identity();
    return e;
  }
  const double f = 0.5 * (a - b).norm();
  Vec3 r(f, f * (f / (f + robot_r)), f * (f / (f + robot_r)));
  const Mat3 ri = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), b - a).toRotationMatrix();
  Mat3 rf = ri;
  // The points inside (metric distance <= 1) of `from`, and the nearest of them (the last of
  // equal ones, as its loop keeps it); false when none is inside.
  auto inside = [&](const std::vector<Vec3>& from, std::vector<Vec3>* out, Vec3* nearest) {
    const Vec3 inv_r = r.cwiseInverse();
    std::vector<Vec3> kept;
    double best = std::numeric_limits<double>::max();
    for (const Vec3& p : from) {
      const double d = inv_r.cwiseProduct(rf.transpose() * (p - e.center)).norm();
      if (d <= 1.0) {
        kept.push_back(p);
        if (d <= best) {
          best = d;
          *nearest = p;
        }
      }
    }
    *out = std::move(kept);
    return !out->empty();
  };
  std::vector<Vec3> obs, obs_inside;
  Vec3 pw = Vec3::Zero();
  auto result = [&]() {
    const Mat3 shape = rf * r.cwiseAbs2().asDiagonal() * rf.transpose();
    e.L = shape.llt().matrixL();
    return e;
  };
  // The first pass tests every point of the window (3 000 to 12 000 in a paper trial's Initial
  // call), most of them far outside the thin starting ellipsoid: those outside its bounding box
  // (half-extent sqrt(sum_j (R_kj r_j)^2) along axis k), grown by a relative 1e-9 and 1e-12 m, are
  // not tested. A point with computed distance <= 1 lies within 1 + 1e-15 of the ellipsoid (the
  // distance's rounding), so within the box long before its margin: the same points are kept, in
  // the same order, with the same distances (test Ciri.SupersSeedBoxHoldsEveryPointTheFullTestKeeps).
  // Measured (callgrind, BM_Replay/spot's Initial call): the call 54.01 -> 51.89 M instructions.
  const Aabb box = SupersSeedBox(e.center, ri, r);
  std::vector<Vec3> candidates;
  for (const Vec3& p : points) {
    if (p[0] >= box.lo[0] && p[0] <= box.hi[0] && p[1] >= box.lo[1] && p[1] <= box.hi[1] && p[2] >= box.lo[2] &&
        p[2] <= box.hi[2]) {
      candidates.push_back(p);
    }
  }
  if (!inside(candidates, &obs, &pw)) return result();
  obs_inside = obs;
  for (int iter = 0; iter < 100; ++iter) {
    Vec3 pe = ri.transpose() * (pw - e.center);
    const double roll = std::atan2(pe.z(), pe.y());
    rf = ri * Eigen::Quaterniond(std::cos(roll / 2), std::sin(roll / 2), 0, 0).toRotationMatrix();
    pe = rf.transpose() * (pw - e.center);
    if (pe.x() < r.x()) r.y() = std::abs(pe.y()) / std::sqrt(1.0 - (pe.x() / r.x()) * (pe.x() / r.x()));
    std::vector<Vec3> still;
    if (!inside(obs_inside, &still, &pw)) break;
    obs_inside = std::move(still);
  }
  if (!inside(obs, &obs_inside, &pw)) return result();
  for (int iter = 0; iter < 100; ++iter) {
    const Vec3 pe = rf.transpose() * (pw - e.center);
    const double dd = 1.0 - (pe.x() / r.x()) * (pe.x() / r.x()) - (pe.y() / r.y()) * (pe.y() / r.y());
    if (dd > 1e-10) r.z() = std::abs(pe.z()) / std::sqrt(dd);
    std::vector<Vec3> still;
    if (!inside(obs_inside, &still, &pw)) break;
    obs_inside = std::move(still);
  }
  return result();
}

Aabb SupersSeedBox(const Vec3& center, const Mat3& rotation, const Vec3& axes) {
  Vec3 half;
  for (int k = 0; k < 3; ++k) half[k] = rotation.row(k).cwiseProduct(axes.transpose()).norm() * (1.0 + 1e-9) + 1e-12;
  return Aabb{center - half, center + half};
}

CorridorOptions WithCodesCiri(CorridorOptions options) {
  options.supers_seed = true;
  options.mvie.solver = MvieSolver::kFiri;
  return options;
}


const char* to_string(CorridorStatus s) {
  switch (s) {
    case CorridorStatus::kSuccess: return "success";
    case CorridorStatus::kSeedInCollision: return "seed_in_collision";
    case CorridorStatus::kInvalidInput: return "invalid_input";
    case CorridorStatus::kEmptyPolytope: return "empty_polytope";
    case CorridorStatus::kNumericalFailure: return "numerical_failure";
    case CorridorStatus::kEmptyPath: return "empty_path";
  }
  return "unknown";
}

Aabb SeedBox(const Vec3& a, const Vec3& b, const CorridorOptions& options) {
  Aabb box;
  box.lo = a.cwiseMin(b).array() - options.box_margin_m;
  box.hi = a.cwiseMax(b).array() + options.box_margin_m;
  if (options.clip_to_bounds) {
    box.lo = box.lo.cwiseMax(options.bounds.lo).cwiseMin(a.cwiseMin(b));
    box.hi = box.hi.cwiseMin(options.bounds.hi).cwiseMax(a.cwiseMax(b));
  }
  return box;
}

PolytopeResult BuildPolytope(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points,
                             const Aabb& box, const CorridorOptions& options) {
  PolytopeResult out;
  const double r = options.robot_radius_m;
  if (!a.allFinite() || !b.allFinite() || !box.lo.allFinite() || !box.hi.allFinite() || !(r >= 0.0)) {
    out.status = CorridorStatus::kInvalidInput;
    out.message = "non-finite seed, box or radius";
    return out;
  }
  if (!box.contains(a) || !box.contains(b)) {
    out.status = CorridorStatus::kInvalidInput;
    out.message = "seed outside the bounding box";
    return out;
  }
  // Only points within r of the box can come closer than r to the polytope; the box faces keep
  // every other point at least r away.
  // A point farther than r (plus 1e-9 m, above the rounding of the closest point) from the seed
  // segment's own box along some axis is farther than r from the segment: no closest-point test.
  //
  // Scalar tests on bounds computed once (the same doubles: box.lo - r, box.hi + r) instead of
  // Eigen array comparisons and allFinite per point: BuildPolytope's own instructions (this loop,
  // the seed ellipsoid and the blocks) 5.92 -> 4.82 M in BM_Replay/spot's Initial call, whose
  // windows hand it 3 000 to 12 000 points, about 90 % kept. The box test comes first; a point that passes it is finite whatever the bounds (NaN
  // fails every comparison, -inf every x > lo, +inf every x < hi), so testing finiteness only for
  // the points outside the box reports a non-finite point at the same place in the loop as before.
  std::vector<Vec3> near;
  near.reserve(points.size());
  const Vec3 seg_lo = a.cwiseMin(b).array() - (r + 1e-9);
  const Vec3 seg_hi = a.cwiseMax(b).array() + (r + 1e-9);
  const double lo0 = box.lo[0] - r, lo1 = box.lo[1] - r, lo2 = box.lo[2] - r;
  const double hi0 = box.hi[0] + r, hi1 = box.hi[1] + r, hi2 = box.hi[2] + r;
  for (const Vec3& p : points) {
    const double x = p[0], y = p[1], z = p[2];
    if (x > lo0 && y > lo1 && z > lo2 && x < hi0 && y < hi1 && z < hi2) {
      if (x >= seg_lo[0] && y >= seg_lo[1] && z >= seg_lo[2] && x <= seg_hi[0] && y <= seg_hi[1] &&
          z <= seg_hi[2] && (ClosestOnSegment(a, b, p) - p).squaredNorm() < r * r) {
        out.status = CorridorStatus::kSeedInCollision;
        out.message = "an obstacle point lies within the robot radius of the seed segment";
        return out;
      }
      near.push_back(p);
    } else if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z))) {
      out.status = CorridorStatus::kInvalidInput;
      out.message = "non-finite obstacle point";
      return out;
    }
  }
  Ellipsoid ell = options.supers_seed ? SupersSeedEllipsoid(a, b, near, r) : SeedEllipsoid(a, b, near, r);
  const PointBlocks blocks(near);
  PlaneScratch scratch(static_cast<int>(near.size()), static_cast<int>(blocks.lo.size()));
  const int rounds = std::max(1, options.iterations);
  for (int round = 0; round < rounds; ++round) {
    out.polytope = GeneratePlanes(a, b, near, blocks, box, ell, r, scratch);
    out.ellipsoid = ell;
    if (round + 1 == rounds) break;
    // SPOT's and SUPER's code grow FIRI's ellipsoid from the current one (MvieSolver).
    const MvieResult mvie = options.mvie.solver == MvieSolver::kFiri
                                ? FiriInscribedEllipsoid(out.polytope, ell, options.mvie)
                                : MaxVolumeInscribedEllipsoid(out.polytope, options.mvie);
    if (mvie.status == MvieStatus::kEmptyPolytope) {
      out.status = CorridorStatus::kEmptyPolytope;
      out.message = "polytope has no interior";
      return out;
    }
    if (mvie.status != MvieStatus::kSuccess && mvie.status != MvieStatus::kIterationLimit) {
      out.status = CorridorStatus::kNumericalFailure;
      out.message = std::string("MVIE failed: ") + to_string(mvie.status);
      return out;
    }
    ell = mvie.ellipsoid;
  }
  if (!out.polytope.A.allFinite() || !out.polytope.b.allFinite()) {
    out.status = CorridorStatus::kNumericalFailure;
    out.message = "non-finite polytope";
    return out;
  }
  // Interior check: the seed midpoint is strictly inside unless the polytope is flat there.
  const Vec3 mid = 0.5 * (a + b);
  if (!(out.polytope.max_violation(mid) < -1e-9)) {
    const ChebyshevResult cheb = ChebyshevCenter(out.polytope, options.mvie);
    if (cheb.status == MvieStatus::kEmptyPolytope || cheb.radius_m <= 1e-9) {
      out.status = CorridorStatus::kEmptyPolytope;
      out.message = "polytope has no interior";
      return out;
    }
  }
  out.status = CorridorStatus::kSuccess;
  return out;
}

CorridorResult BuildCorridor(const std::vector<Vec3>& path, const std::vector<Vec3>& points,
                             const CorridorOptions& options) {
  CorridorResult out;
  if (path.size() < 2) {
    out.status = CorridorStatus::kEmptyPath;
    out.message = "path needs at least two nodes";
    return out;
  }
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    PolytopeResult pr = BuildPolytope(path[i], path[i + 1], points, SeedBox(path[i], path[i + 1], options), options);
    if (pr.status != CorridorStatus::kSuccess) {
      out.status = pr.status;
      out.failed_segment = static_cast<int>(i);
      out.message = "segment " + std::to_string(i) + ": " + pr.message;
      out.polytopes.clear();
      return out;
    }
    out.polytopes.push_back(std::move(pr.polytope));
  }
  out.status = CorridorStatus::kSuccess;
  return out;
}

}  // namespace spot
