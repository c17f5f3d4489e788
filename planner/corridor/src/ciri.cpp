// CIRI plane generation. Points are visited once per round in ascending ellipsoid-metric distance:
// the first not-yet-dropped point is exactly "the nearest remaining point", so one sort replaces a
// search per plane. A point is dropped only when its whole robot-radius sphere lies beyond a plane
// (n.p - d >= r); that is what makes the clearance guarantee of ciri.hpp exact.
#include "spot/corridor/ciri.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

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

// One round: box faces plus one tangent plane per remaining point, nearest first.
HPolytope GeneratePlanes(const Vec3& a, const Vec3& b, const std::vector<Vec3>& points, const Aabb& box,
                         const Ellipsoid& ell, double r) {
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
  // same expressions; ties by index as in the sort (the remaining list stays in index order). The
  // sort of every point (std::sort with an indirect comparator) was a third of a 30-obstacle
  // Initial cycle; the remaining set shrinks to nothing after a few dozen planes.
  std::vector<Vec3> normals;
  std::vector<double> offsets;
  std::vector<int> remaining(n);
  std::iota(remaining.begin(), remaining.end(), 0);
  std::size_t next = 0;
  for (std::size_t k = 1; k < remaining.size(); ++k) {
    if (dist[remaining[k]] < dist[remaining[next]]) next = k;
  }
  while (!remaining.empty()) {
    const int idx = remaining[next];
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
    // Keep the points the new plane does not drop (idx itself goes), and find the nearest of them.
    std::size_t kept = 0;
    next = 0;
    for (std::size_t k = 0; k < remaining.size(); ++k) {
      const int j = remaining[k];
      if (j == idx || normal.dot(points[j]) - offset >= r) continue;
      if (kept > 0 && dist[j] < dist[remaining[next]]) next = kept;
      remaining[kept++] = j;
    }
    remaining.resize(kept);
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
  std::vector<Vec3> near;
  near.reserve(points.size());
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      out.status = CorridorStatus::kInvalidInput;
      out.message = "non-finite obstacle point";
      return out;
    }
    if ((p.array() > box.lo.array() - r).all() && (p.array() < box.hi.array() + r).all()) {
      if ((ClosestOnSegment(a, b, p) - p).squaredNorm() < r * r) {
        out.status = CorridorStatus::kSeedInCollision;
        out.message = "an obstacle point lies within the robot radius of the seed segment";
        return out;
      }
      near.push_back(p);
    }
  }
  Ellipsoid ell = SeedEllipsoid(a, b, near, r);
  const int rounds = std::max(1, options.iterations);
  for (int round = 0; round < rounds; ++round) {
    out.polytope = GeneratePlanes(a, b, near, box, ell, r);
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
