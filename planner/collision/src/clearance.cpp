// Clearance map: static index + spatio-temporal grid + the "free beyond range" rule.
#include "spot/collision/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace spot {

const char* to_string(ClearanceTerms t) {
  switch (t) {
    case ClearanceTerms::kBoth: return "both";
    case ClearanceTerms::kStaticOnly: return "static_only";
    case ClearanceTerms::kDynamicOnly: return "dynamic_only";
  }
  return "unknown";
}

ClearanceMap::ClearanceMap()
    : static_(MakeStaticIndex(StaticIndexBackend::kBruteForce, {})),
      grid_(std::make_shared<StHashGrid>()) {}

ClearanceMap::ClearanceMap(std::vector<Vec3> static_points, const std::vector<Vec3>& dynamic_points,
                           const std::vector<Vec3>& dynamic_velocities, double t_start_s,
                           const Vec3& sensor_origin, const ClearanceOptions& options)
    : static_(MakeStaticIndex(options.static_backend, std::move(static_points))),
      origin_(sensor_origin),
      options_(options) {
  auto grid = std::make_shared<StHashGrid>();
  grid->build(dynamic_points, dynamic_velocities, t_start_s, options.grid);
  grid_ = std::move(grid);
  if (!grid_->empty()) prediction_end_s_ = grid_->t_start_s() + grid_->options().horizon_s;
  if (options_.free_beyond_range) {
    const double r = options_.sensing_range_m + options_.r_max_m;
    free_range_sq_ = r * r;
  }
}

ClearanceMap ClearanceMap::FromCloud(const PointCloud& cloud, const Vec3& sensor_origin,
                                     const ClearanceOptions& options) {
  std::vector<Vec3> stat, dyn, vel;
  stat.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i < cloud.velocities.size() && cloud.is_dynamic(i)) {
      dyn.push_back(cloud.points[i]);
      vel.push_back(cloud.velocities[i]);
    } else {
      stat.push_back(cloud.points[i]);
    }
  }
  return ClearanceMap(std::move(stat), dyn, vel, cloud.stamp_s, sensor_origin, options);
}

bool ClearanceMap::beyond_range(const Vec3& p) const {
  return (p - origin_).squaredNorm() > free_range_sq_;
}

double ClearanceMap::static_distance(const Vec3& p) const {
  if (beyond_range(p)) return std::numeric_limits<double>::infinity();
  return static_->distance(p);
}

double ClearanceMap::dynamic_distance(const Vec3& p, double t_s) const {
  if (beyond_range(p) || beyond_horizon(t_s)) return std::numeric_limits<double>::infinity();
  return grid_->distance(p, t_s);
}

ClearanceSample ClearanceMap::query(const Vec3& p, double t_s) const {
  ClearanceSample s;
  if (beyond_range(p)) {
    s.beyond_range = true;
    return s;
  }
  s.static_m = static_->distance(p);
  s.beyond_horizon = beyond_horizon(t_s);
  if (!s.beyond_horizon) s.dynamic_m = grid_->distance(p, t_s);
  s.clearance_m = std::min(s.static_m, s.dynamic_m);
  return s;
}

double ClearanceMap::clearance(const Vec3& p, double t_s) const {
  if (beyond_range(p)) return std::numeric_limits<double>::infinity();
  // Dynamic first: it is the cheaper query and usually the binding one near moving obstacles.
  const double d = beyond_horizon(t_s) ? std::numeric_limits<double>::infinity() : grid_->distance(p, t_s);
  return std::min(d, static_->distance(p));
}

double ClearanceMap::clearance_capped(const Vec3& p, double t_s, double cap_m) const {
  if (beyond_range(p)) return cap_m;
  const double d = beyond_horizon(t_s) ? cap_m : grid_->distance_capped(p, t_s, cap_m);
  return static_->distance_within(p, d);
}

int EdgeSampleCount(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                    const EdgeCheckOptions& edge) {
  const double len = (p1 - p0).norm();
  const double dur = std::abs(t1_s - t0_s);
  double steps = 1.0;
  if (edge.step_m > 0.0) steps = std::max(steps, std::ceil(len / edge.step_m));
  if (edge.step_s > 0.0) steps = std::max(steps, std::ceil(dur / edge.step_s));
  if (!std::isfinite(steps)) steps = 1.0;
  steps = std::min(steps, 1e6);
  return static_cast<int>(steps) + 1;
}

namespace {

double TermsAt(const ClearanceMap& m, const Vec3& p, double t, ClearanceTerms terms) {
  switch (terms) {
    case ClearanceTerms::kStaticOnly: return m.static_distance(p);
    case ClearanceTerms::kDynamicOnly: return m.dynamic_distance(p, t);
    case ClearanceTerms::kBoth: break;
  }
  return m.clearance(p, t);
}

// The selected terms at (p, t), capped at cap_m (exact below it).
double TermsCapped(const ClearanceMap& m, const Vec3& p, double t, ClearanceTerms terms, double cap_m) {
  if (m.beyond_range(p)) return cap_m;
  switch (terms) {
    case ClearanceTerms::kStaticOnly: return m.static_index().distance_within(p, cap_m);
    case ClearanceTerms::kDynamicOnly: return m.beyond_horizon(t) ? cap_m : m.grid().distance_capped(p, t, cap_m);
    case ClearanceTerms::kBoth: break;
  }
  return m.clearance_capped(p, t, cap_m);
}

}  // namespace

double ClearanceMap::edge_clearance(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                                    const EdgeCheckOptions& edge, ClearanceTerms terms) const {
  const int n = EdgeSampleCount(p0, t0_s, p1, t1_s, edge);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    best = std::min(best, TermsAt(*this, p0 + s * (p1 - p0), t0_s + s * (t1_s - t0_s), terms));
  }
  return best;
}

bool ClearanceMap::edge_is_clear(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                                 double min_clearance_m, const EdgeCheckOptions& edge,
                                 ClearanceTerms terms) const {
  const int n = EdgeSampleCount(p0, t0_s, p1, t1_s, edge);
  if (terms == ClearanceTerms::kDynamicOnly && grid_->empty()) return true;
  if (terms == ClearanceTerms::kStaticOnly && static_->size() == 0) return true;
  if (terms == ClearanceTerms::kDynamicOnly) return dynamic_edge_is_clear(p0, t0_s, p1, t1_s, n, min_clearance_m);
  // End points first (most likely to fail near a node that barely passed), then the interior.
  for (int i : {n - 1, 0}) {
    const double s = static_cast<double>(i) / (n - 1);
    if (TermsCapped(*this, p0 + s * (p1 - p0), t0_s + s * (t1_s - t0_s), terms, min_clearance_m) <
        min_clearance_m) {
      return false;
    }
  }
  for (int i = 1; i + 1 < n; ++i) {
    const double s = static_cast<double>(i) / (n - 1);
    if (TermsCapped(*this, p0 + s * (p1 - p0), t0_s + s * (t1_s - t0_s), terms, min_clearance_m) <
        min_clearance_m) {
      return false;
    }
  }
  return true;
}

// The dense check's verdict with fewer grid queries. A query capped at probe >= min_clearance_m
// answers min(D_i, probe) <= D_i (the grid's contract), D_i the distance from sample i to the points
// propagated to its bin k_i; the verdict of sample i is the same as with the cap min_clearance_m
// (below the threshold both are D_i, above it both pass). Any later sample j is at |s_j - s_i| len
// from sample i, and each point moves at most v_max |k_j - k_i| time_bin_s between the two bins, so
// D_j >= D_i - |s_j - s_i| len - v_max |k_j - k_i| time_bin_s (triangle inequality): while that bound
// stays above min_clearance_m (by kSkipMarginM, far above the rounding of positions and distances),
// sample j passes and is not queried. Samples beyond range or horizon pass (free) and bound nothing.
// The probe is the cell size (the grid's largest exact radius): BM_SpotInitialCycle measured 58.8 M
// instructions with the dense check, 56.1 M with probe 1 m, 54.2 M with 2 m (the cell); the planning
// of 30-obstacle paper trial 37 7.37 G with 1 m, 7.20 G with 2 m. The samples go in edge order (the
// dense check's end points first served no purpose here: ST-RRT*'s end points are nodes, already
// checked at clearance r_min_m > the edge threshold).
bool ClearanceMap::dynamic_edge_is_clear(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s, int n,
                                         double min_clearance_m) const {
  constexpr double kSkipMarginM = 1e-9;
  const double v_max = grid_->max_speed_mps();
  const double bin_s = grid_->options().time_bin_s;
  const double len = (p1 - p0).norm();
  const double cell_m = grid_->options().cell_size_m;
  const bool can_skip = std::isfinite(v_max) && std::isfinite(len) && std::isfinite(bin_s) && cell_m > min_clearance_m;
  const double probe = can_skip ? cell_m : min_clearance_m;
  int i = 0;
  while (i < n) {
    const double s = static_cast<double>(i) / (n - 1);
    const Vec3 q = p0 + s * (p1 - p0);
    const double t = t0_s + s * (t1_s - t0_s);
    ++i;
    if (beyond_range(q) || beyond_horizon(t)) continue;
    const double d = grid_->distance_capped(q, t, probe);
    if (d < min_clearance_m) return false;
    if (!can_skip) continue;
    const int bin = grid_->nearest_bin(t);
    const double slack = d - min_clearance_m - kSkipMarginM;
    for (; i < n; ++i) {
      const double sj = static_cast<double>(i) / (n - 1);
      const double tj = t0_s + sj * (t1_s - t0_s);
      const double moved = (sj - s) * len + v_max * std::abs(grid_->nearest_bin(tj) - bin) * bin_s;
      if (!(moved <= slack)) break;
    }
  }
  return true;
}

}  // namespace spot
