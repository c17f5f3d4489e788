// CIRI plane generation. Points are visited once per round in ascending ellipsoid-metric distance:
// the first not-yet-dropped point is exactly "the nearest remaining point", so one sort replaces a
// search per plane. A point is dropped only when its whole robot-radius sphere lies beyond a plane
// (n.p - d >= r); that is what makes the clearance guarantee of ciri.hpp exact.
#include "spot/corridor/ciri.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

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
  static constexpr int kSize = 16;
  static constexpr double kBlockMarginM = 1e-7;
  std::vector<Vec3> lo, hi;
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

// One round: box faces plus one tangent plane per remaining point, nearest first.
HPolytope GeneratePlanes(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, const PointBlocks& blocks,
                         const Aabb& box, const Ellipsoid& ell, double r) {
  HPolytope poly = HPolytope::FromAabb(box);
  const Eigen::TriangularView<const Mat3, Eigen::Lower> l = ell.L.triangularView<Eigen::Lower>();
  const int n = static_cast<int>(points.size());
  std::vector<double> dist(n);
  std::vector<Vec3> local(n);
  for (int i = 0; i < n; ++i) {
    local[i] = l.solve(points[i] - ell.center);
    dist[i] = local[i].squaredNorm();
  }
  // Nearest first, each point either dropped by a plane of a nearer one (farther than r beyond it)
  // or turned into a plane. Done as "take the nearest remaining point, make its plane, drop every
  // remaining point beyond it": the remaining points are never dropped by an earlier plane, so the
  // nearest of them is the next point the sorted pass would keep, and a point dropped here is one
  // that pass drops (the plane comes from a nearer point). Same planes in the same order, with the
  // same expressions; ties by index as in the sort. The sort of every point (std::sort with an
  // indirect comparator) was a third of a 30-obstacle Initial cycle. The remaining points are kept
  // per block (in index order) with each block's nearest (ties: lowest index); a plane visits the
  // blocks, and the points only of the blocks it straddles: at 30 obstacles a polytope's window
  // holds up to 20 000 points and a round about 10 planes, so the pass over every remaining point
  // per plane was 40 % of a paper trial's worst planning call.
  // Block k's remaining points are alive[k * kSize, k * kSize + count[k]), in index order.
  constexpr int kSize = PointBlocks::kSize;
  const int nb = static_cast<int>(blocks.lo.size());
  std::vector<int> alive(static_cast<std::size_t>(n));
  std::iota(alive.begin(), alive.end(), 0);
  std::vector<int> count(static_cast<std::size_t>(nb));
  std::vector<int> best(static_cast<std::size_t>(nb), -1);  // index of the block's nearest, -1: empty
  auto refresh = [&](int k) {
    best[k] = -1;
    for (int q = k * kSize; q < k * kSize + count[k]; ++q) {
      if (best[k] < 0 || dist[alive[q]] < dist[best[k]]) best[k] = alive[q];
    }
  };
  for (int k = 0; k < nb; ++k) {
    count[k] = std::min(n, (k + 1) * kSize) - k * kSize;
    refresh(k);
  }
  std::vector<Vec3> normals;
  std::vector<double> offsets;
  for (;;) {
    int idx = -1;
    for (int k = 0; k < nb; ++k) {
      if (best[k] >= 0 && (idx < 0 || dist[best[k]] < dist[idx])) idx = best[k];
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
    // Drop the points beyond the new plane (idx itself goes) and refresh the blocks' nearest.
    const int idx_block = idx / kSize;
    for (int k = 0; k < nb; ++k) {
      if (best[k] < 0) continue;
      const auto [mn, mx] = blocks.range(k, normal);
      if (mn - offset >= r + PointBlocks::kBlockMarginM) {  // every point beyond: all dropped
        count[k] = 0;
        best[k] = -1;
        continue;
      }
      if (mx - offset < r - PointBlocks::kBlockMarginM && k != idx_block) continue;  // none dropped
      int kept = k * kSize;
      for (int q = k * kSize; q < k * kSize + count[k]; ++q) {
        const int j = alive[q];
        if (j == idx || normal.dot(points[j]) - offset >= r) continue;
        alive[kept++] = j;
      }
      count[k] = kept - k * kSize;
      refresh(k);
    }
  }
  for (size_t k = 0; k < normals.size(); ++k) poly.add_halfspace(normals[k], offsets[k]);
  return poly;
}

}  // namespace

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
  std::vector<Vec3> near;
  near.reserve(points.size());
  const Vec3 seg_lo = a.cwiseMin(b).array() - (r + 1e-9);
  const Vec3 seg_hi = a.cwiseMax(b).array() + (r + 1e-9);
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      out.status = CorridorStatus::kInvalidInput;
      out.message = "non-finite obstacle point";
      return out;
    }
    if ((p.array() > box.lo.array() - r).all() && (p.array() < box.hi.array() + r).all()) {
      if ((p.array() >= seg_lo.array()).all() && (p.array() <= seg_hi.array()).all() &&
          (ClosestOnSegment(a, b, p) - p).squaredNorm() < r * r) {
        out.status = CorridorStatus::kSeedInCollision;
        out.message = "an obstacle point lies within the robot radius of the seed segment";
        return out;
      }
      near.push_back(p);
    }
  }
  Ellipsoid ell = SeedEllipsoid(a, b, near, r);
  const PointBlocks blocks(near);
  const int rounds = std::max(1, options.iterations);
  for (int round = 0; round < rounds; ++round) {
    out.polytope = GeneratePlanes(a, b, near, blocks, box, ell, r);
    out.ellipsoid = ell;
    if (round + 1 == rounds) break;
    const MvieResult mvie = MaxVolumeInscribedEllipsoid(out.polytope, options.mvie);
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
