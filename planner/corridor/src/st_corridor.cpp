// Spatio-temporal corridor: the paper's O_ij = O^s u O^d_ij (Sec. III-C) per segment, CIRI per
// segment, then joining polytopes where consecutive polytopes barely overlap. Long segments are split
// rather than truncated: a truncated window would silently ignore obstacles arriving late in it.
#include "spot/corridor/st_corridor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "spot/corridor/ellipsoid.hpp"
#include "spot/corridor/vertices.hpp"

namespace spot {
namespace {

PathNode Lerp(const PathNode& a, const PathNode& b, double s) {
  PathNode n;
  n.p = a.p + s * (b.p - a.p);
  n.t_s = a.t_s + s * (b.t_s - a.t_s);
  return n;
}

}  // namespace

namespace {

// Both WindowObstaclePoints: with a box, a track (or static point) is left out when it is finite and
// along some axis every copy is <= lo - margin or every copy is >= hi + margin, which is when
// BuildPolytope's filter ((p > lo - r) and (p < hi + r) on every axis) drops each copy. A track's
// coordinates are monotone in t (p + v (t - stamp) in rounded arithmetic too), so its first and
// last copies bound every copy. At 30 obstacles a window holds up to 40 000 points, most of them
// far from its box.
std::vector<Vec3> WindowPoints(const PointCloud& cloud, double t0_s, double t1_s, double dt_s, const Aabb* box,
                               double margin_m) {
  std::vector<double> times;
  const double step = dt_s > 0.0 ? dt_s : std::max(t1_s - t0_s, 1.0);
  for (int k = 0;; ++k) {
    const double t = t0_s + k * step;
    if (t >= t1_s - 1e-9) break;
    times.push_back(t);
  }
  times.push_back(t1_s);
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (box) {
    lo = box->lo.array() - margin_m;
    hi = box->hi.array() + margin_m;
  }
  // Which points stay, then the exact size: growing the vector by doubling (the old reserve of 2
  // per point) was 3.5 M instructions of copies in the worst call of paper trial 37.
  // Scalar code with the expressions of the former Eigen one (p + v (t - stamp) per coordinate,
  // allFinite as a sum of x - x), written in place instead of pushed: 3.83 -> 2.83 M instructions
  // in BM_Replay/spot's Initial call.
  const double s_first = times.front() - cloud.stamp_s;
  const double s_last = times.back() - cloud.stamp_s;
  std::vector<std::uint8_t> keep(cloud.size(), 0);
  std::size_t size = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3 v = i < cloud.velocities.size() ? cloud.velocities[i] : Vec3::Zero();
    const bool moving = v.squaredNorm() != 0.0;
    if (box) {
      // Left out when the first and last copies are finite and, along some axis, both at or
      // beyond the same side of the grown box.
      const Vec3& p = cloud.points[i];
      if (moving) {
        const double f0 = p[0] + v[0] * s_first, f1 = p[1] + v[1] * s_first, f2 = p[2] + v[2] * s_first;
        const double l0 = p[0] + v[0] * s_last, l1 = p[1] + v[1] * s_last, l2 = p[2] + v[2] * s_last;
        // x - x is 0 for finite x, NaN otherwise: one test for the six values.
        const bool finite = (f0 - f0) + (f1 - f1) + (f2 - f2) + (l0 - l0) + (l1 - l1) + (l2 - l2) == 0.0;
        if (finite && ((f0 <= lo[0] && l0 <= lo[0]) || (f0 >= hi[0] && l0 >= hi[0]) ||
                       (f1 <= lo[1] && l1 <= lo[1]) || (f1 >= hi[1] && l1 >= hi[1]) ||
                       (f2 <= lo[2] && l2 <= lo[2]) || (f2 >= hi[2] && l2 >= hi[2]))) {
          continue;
        }
      } else {
        const double x = p[0], y = p[1], z = p[2];
        const bool finite = (x - x) + (y - y) + (z - z) == 0.0;
        if (finite && (x <= lo[0] || x >= hi[0] || y <= lo[1] || y >= hi[1] || z <= lo[2] || z >= hi[2])) continue;
      }
    }
    keep[i] = moving ? 2 : 1;
    size += moving ? times.size() : 1;
  }
  std::vector<Vec3> out(size);
  Vec3* o = out.data();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (keep[i] == 1) {
      *o++ = cloud.points[i];
    } else if (keep[i] == 2) {
      const Vec3& p = cloud.points[i];
      const Vec3& v = cloud.velocities[i];
      for (double t : times) {
        const double s = t - cloud.stamp_s;
        *o++ = Vec3(p[0] + v[0] * s, p[1] + v[1] * s, p[2] + v[2] * s);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Vec3> WindowObstaclePoints(const PointCloud& cloud, double t0_s, double t1_s, double dt_s) {
  return WindowPoints(cloud, t0_s, t1_s, dt_s, nullptr, 0.0);
}

std::vector<Vec3> WindowObstaclePoints(const PointCloud& cloud, double t0_s, double t1_s, double dt_s,
                                       const Aabb& box, double margin_m) {
  return WindowPoints(cloud, t0_s, t1_s, dt_s, &box, margin_m);
}

namespace {

// False (with out->status/failed_segment/message) unless the path has two or more finite nodes
// with strictly increasing times.
bool ValidatePath(const std::vector<PathNode>& path, StCorridorResult* out) {
  if (path.size() < 2) {
    out->status = CorridorStatus::kEmptyPath;
    out->message = "path needs at least two nodes";
    return false;
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].p.allFinite() || !std::isfinite(path[i].t_s) || (i > 0 && !(path[i].t_s > path[i - 1].t_s))) {
      out->status = CorridorStatus::kInvalidInput;
      out->failed_segment = static_cast<int>(i > 0 ? i - 1 : 0);
      out->message = "path nodes must be finite with strictly increasing times";
      return false;
    }
  }
  return true;
}

// Seeds: nodes until max_length_m of path (the node that reaches it included), long windows split.
// *source receives the path segment of each seed window.
std::vector<PathNode> SeedNodes(const std::vector<PathNode>& path, const StCorridorOptions& options,
                                std::vector<int>* source) {
  std::vector<PathNode> nodes{path[0]};
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < path.size() && length < options.max_length_m; ++i) {
    length += (path[i + 1].p - path[i].p).norm();
    const double dt = path[i + 1].t_s - path[i].t_s;
    const bool near_root = options.near_root_window_s > 0.0 && options.near_root_span_s > 0.0 &&
                           path[i].t_s < path[0].t_s + options.near_root_span_s;
    if (!near_root) {
      const int parts = options.max_window_s > 0.0 ? std::max(1, static_cast<int>(std::ceil(dt / options.max_window_s - 1e-9))) : 1;
      for (int k = 1; k <= parts; ++k) {
        nodes.push_back(k == parts ? path[i + 1] : Lerp(path[i], path[i + 1], static_cast<double>(k) / parts));
        source->push_back(static_cast<int>(i));
      }
      continue;
    }
    // Near the root: windows of at most near_root_window_s until near_root_span_s after the root,
    // then max_window_s; a remainder shorter than a quarter window joins the previous window.
    const double t_root_end = path[0].t_s + options.near_root_span_s;
    double t = path[i].t_s;
    while (t < path[i + 1].t_s - 1e-9) {
      const double w = t < t_root_end - 1e-9 ? options.near_root_window_s
                                             : (options.max_window_s > 0.0 ? options.max_window_s : dt);
      double next = std::min(path[i + 1].t_s, t + w);
      if (path[i + 1].t_s - next < 0.25 * w) next = path[i + 1].t_s;
      nodes.push_back(next >= path[i + 1].t_s ? path[i + 1] : Lerp(path[i], path[i + 1], (next - path[i].t_s) / dt));
      source->push_back(static_cast<int>(i));
      t = next;
    }
  }
  return nodes;
}

// The polytope of one window [a, b] around the obstacles predicted over its time span.
PolytopeResult WindowPolytope(const PathNode& a, const PathNode& b, const PointCloud& cloud,
                              const StCorridorOptions& options) {
  const Aabb box = SeedBox(a.p, b.p, options.ciri);
  const std::vector<Vec3> pts =
      WindowObstaclePoints(cloud, a.t_s, b.t_s, options.prediction_dt_s, box, options.ciri.robot_radius_m);
  PolytopeResult pr = BuildPolytope(a.p, b.p, pts, box, options.ciri);
  pr.polytope.t_begin_s = a.t_s;
  pr.polytope.t_end_s = b.t_s;
  return pr;
}

// One polytope per seed window into out->corridor; false (with out's failure fields and an empty
// corridor) at the first window that fails.
bool BuildWindowPolytopes(const std::vector<PathNode>& nodes, const std::vector<int>& source,
                          const PointCloud& cloud, const StCorridorOptions& options,
                          StCorridorResult* out) {
  StCorridor& cor = out->corridor;
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    PolytopeResult pr = WindowPolytope(nodes[k], nodes[k + 1], cloud, options);
    if (pr.status != CorridorStatus::kSuccess) {
      out->status = pr.status;
      out->failed_segment = source[k];
      out->message = "segment " + std::to_string(source[k]) + ": " + pr.message;
      out->corridor = StCorridor{};
      return false;
    }
    cor.polytopes.push_back(std::move(pr.polytope));
  }
  cor.nodes = nodes;
  cor.source_segment = source;
  return true;
}

// Joining polytopes where neighbours barely overlap (processed back to front so indices hold).
void JoinThinOverlaps(const PointCloud& cloud, const StCorridorOptions& options, StCorridor* cor) {
  MvieOptions cheb_options;
  cheb_options.gap_tolerance = 1e-4;
  for (int k = static_cast<int>(cor->polytopes.size()) - 2; k >= 0; --k) {
    const ChebyshevResult overlap = ChebyshevCenter(Intersect(cor->polytopes[k], cor->polytopes[k + 1]), cheb_options);
    if (overlap.radius_m >= options.min_overlap_m) continue;
    const PathNode& prev = cor->nodes[k];
    const PathNode& mid = cor->nodes[k + 1];
    const PathNode& next = cor->nodes[k + 2];
    const double len_prev = (mid.p - prev.p).norm();
    const double len_next = (next.p - mid.p).norm();
    if (len_prev <= 1e-9 || len_next <= 1e-9) continue;
    const double h_prev = std::min(options.join_half_length_m, 0.25 * len_prev);
    const double h_next = std::min(options.join_half_length_m, 0.25 * len_next);
    const PathNode a = Lerp(mid, prev, h_prev / len_prev);
    const PathNode b = Lerp(mid, next, h_next / len_next);
    PolytopeResult pr = WindowPolytope(a, b, cloud, options);
    if (pr.status != CorridorStatus::kSuccess) continue;  // keep the thin overlap
    cor->polytopes.insert(cor->polytopes.begin() + k + 1, std::move(pr.polytope));
    cor->nodes[k + 1] = a;
    cor->nodes.insert(cor->nodes.begin() + k + 2, b);
    cor->source_segment.insert(cor->source_segment.begin() + k + 1, -1);
  }
}

}  // namespace

StCorridorResult BuildSpatioTemporalCorridor(const std::vector<PathNode>& path, const PointCloud& cloud,
                                             const StCorridorOptions& options) {
  StCorridorResult out;
  if (!ValidatePath(path, &out)) return out;
  std::vector<int> source;
  const std::vector<PathNode> nodes = SeedNodes(path, options, &source);
  if (!BuildWindowPolytopes(nodes, source, cloud, options, &out)) return out;
  JoinThinOverlaps(cloud, options, &out.corridor);
  out.status = CorridorStatus::kSuccess;
  return out;
}

}  // namespace spot
