// Clearance queries for spatio-temporal planning (SPOT paper, Sec. III-B, "Collision checking"):
// the safety margin of a point p at time t is min(static distance (kd-tree), dynamic distance
// (hash grid at t)). Beyond sensing range + r_max from the sensor origin the map reports "free"
// (+infinity), as SPOT does: unseen space is free (mapless design).
//
// Prediction horizon: the dynamic part is a prediction, and it ends at the grid's horizon
// (prediction_end_s() = t_start + horizon_s, 8 s). A query at a later time has no dynamic term
// (+infinity, or the cap): the map answers with the static clearance only, and says so
// (beyond_horizon()). The grid itself would clamp such a query to its last bin, i.e. freeze every
// obstacle at its 8 s position for ever, a check that can be wrong either way; SPOT's code does
// that. A planner that looks beyond the horizon (ST-RRT*'s tree) must re-check those times once a
// fresher map covers them (docs/spot.md "Collision queries").
//
// Also: clearance along an edge (p0, t0) -> (p1, t1) of a spatio-temporal tree, sampled at a spatial
// and a temporal step (whichever gives more samples; both end points included).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "spot/collision/st_hash_grid.hpp"
#include "spot/collision/static_index.hpp"
#include "spot/core/point_cloud.hpp"
#include "spot/core/types.hpp"

namespace spot {

// Parameters of a ClearanceMap (defaults: docs/spot.md, at vmax = 1 m/s).
struct ClearanceOptions {
  // Report +infinity for queries farther than sensing_range_m + r_max_m from the sensor origin.
  bool free_beyond_range = true;
  // Sensing range [m].
  double sensing_range_m = 6.0;
  // Largest free-sphere radius of the tree (r_max) [m].
  double r_max_m = 1.5;
  // Static index implementation.
  StaticIndexBackend static_backend = StaticIndexBackend::kNanoflann;
  // Spatio-temporal hash grid parameters; a bin's first 32 queries scan the points instead of
  // building it (same distances; see StHashGridOptions::scan_queries_before_build).
  StHashGridOptions grid = [] {
    StHashGridOptions g;
    g.scan_queries_before_build = 32;
    return g;
  }();
};

// Static and dynamic parts of one clearance query.
struct ClearanceSample {
  // min(static_m, dynamic_m) [m] (+infinity when free beyond range).
  double clearance_m = std::numeric_limits<double>::infinity();
  // Distance to the nearest static point [m].
  double static_m = std::numeric_limits<double>::infinity();
  // Dynamic distance at the query time (hash-grid contract: exact below the cell size) [m].
  double dynamic_m = std::numeric_limits<double>::infinity();
  // True when the query lay beyond sensing range + r_max (reported free, nothing evaluated).
  bool beyond_range = false;
  // True when the query time lay beyond the prediction horizon (dynamic_m not evaluated).
  bool beyond_horizon = false;
};

// Which parts of the clearance an edge check evaluates.
enum class ClearanceTerms { kBoth, kStaticOnly, kDynamicOnly };
// Name of a ClearanceTerms value.
const char* to_string(ClearanceTerms t);

// Sampling of an edge for clearance checks.
struct EdgeCheckOptions {
  // Largest spatial distance between consecutive samples [m].
  double step_m = 0.2;
  // Largest time between consecutive samples [s].
  double step_s = 0.1;
};

// Static index + hash grid + sensor origin. Immutable once built; const queries are thread-safe.
class ClearanceMap {
 public:
  // An empty map (everything free).
  ClearanceMap();
  // From explicit static points and dynamic points (p, v) observed at t_start_s.
  ClearanceMap(std::vector<Vec3> static_points, const std::vector<Vec3>& dynamic_points,
               const std::vector<Vec3>& dynamic_velocities, double t_start_s,
               const Vec3& sensor_origin, const ClearanceOptions& options = {});
  // From a segmented cloud: points with nonzero velocity are dynamic, the others static; the
  // grid starts at cloud.stamp_s.
  static ClearanceMap FromCloud(const PointCloud& cloud, const Vec3& sensor_origin,
                                const ClearanceOptions& options = {});

  // min(static, dynamic at t) [m]; +infinity beyond range (when enabled).
  double clearance(const Vec3& p, double t_s) const;
  // min(clearance(p, t), cap_m), pruning both searches at cap_m (cheaper) [m].
  double clearance_capped(const Vec3& p, double t_s, double cap_m) const;
  // Both parts of the clearance at (p, t).
  ClearanceSample query(const Vec3& p, double t_s) const;
  // Static part only [m] (honours free_beyond_range).
  double static_distance(const Vec3& p) const;
  // Dynamic part only [m] (honours free_beyond_range; +infinity beyond the prediction horizon).
  double dynamic_distance(const Vec3& p, double t_s) const;
  // True when p is beyond sensing range + r_max from the sensor origin and that option is on.
  bool beyond_range(const Vec3& p) const;
  // End of the dynamic prediction: the grid's t_start + horizon_s [s] (+infinity without dynamic
  // points: there is nothing to predict).
  double prediction_end_s() const { return prediction_end_s_; }
  // True when t_s lies after prediction_end_s(): the dynamic term is not evaluated there.
  bool beyond_horizon(double t_s) const { return t_s > prediction_end_s_; }

  // Minimum of the selected clearance terms over the sampled edge (p0, t0) -> (p1, t1) [m].
  double edge_clearance(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                        const EdgeCheckOptions& edge = {},
                        ClearanceTerms terms = ClearanceTerms::kBoth) const;
  // True when every edge sample has the selected clearance >= min_clearance_m (stops early; the
  // searches are capped at min_clearance_m, so this is much cheaper than edge_clearance()). With
  // kDynamicOnly the searches are capped at the grid's cell size instead, and the samples that
  // provably pass (bounded by the clearance found at an earlier sample, the distance between the
  // samples and the points' largest speed) are not queried: the same verdict, fewer queries.
  bool edge_is_clear(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                     double min_clearance_m, const EdgeCheckOptions& edge = {},
                     ClearanceTerms terms = ClearanceTerms::kBoth) const;

  // The static index.
  const StaticIndex& static_index() const { return *static_; }
  // The spatio-temporal grid.
  const StHashGrid& grid() const { return *grid_; }
  // Sensor origin used for the range cut [m].
  const Vec3& sensor_origin() const { return origin_; }
  // Options used at construction.
  const ClearanceOptions& options() const { return options_; }

 private:
  std::shared_ptr<const StaticIndex> static_;
  std::shared_ptr<const StHashGrid> grid_;
  Vec3 origin_ = Vec3::Zero();
  ClearanceOptions options_;
  double free_range_sq_ = std::numeric_limits<double>::infinity();
  double prediction_end_s_ = std::numeric_limits<double>::infinity();
  // edge_is_clear for ClearanceTerms::kDynamicOnly over n samples (the .cpp says how it skips).
  bool dynamic_edge_is_clear(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s, int n,
                             double min_clearance_m) const;
};

// Number of samples an edge check takes (>= 2): max(ceil(|dp| / step_m), ceil(dt / step_s)) + 1.
int EdgeSampleCount(const Vec3& p0, double t0_s, const Vec3& p1, double t1_s,
                    const EdgeCheckOptions& edge);

}  // namespace spot
