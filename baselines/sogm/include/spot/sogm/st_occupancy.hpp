// Spatio-temporal occupancy grid predicted from tracked obstacles, for the wu2024ICRA baseline
// (Wu, Chen, Shi, Alonso-Mora, "Decentralized multi-agent trajectory planning in dynamic
// environments with spatiotemporal occupancy grid maps", ICRA 2024; docs/baselines.md "wu2024ICRA").
//
// Layers k = 0..K-1 at t_k = t0 + k dt (K = round(horizon / dt) + 1). Each tracked box is modelled
// as the vertical cylinder inscribed in its footprint (radius min(size_x, size_y) / 2, the box's z
// extent) moving at constant velocity from where it was observed at time s (the authors'
// motion-capture states; no boundary reflection: the planner does not know the arena): its centre
// at time t is centre + (t - s) velocity. Layer k holds the occupancy swept over
// [max(t0, t_k - dt/2), t_k + dt/2], so a move between two layers never skips an obstacle. A cell (voxel,
// judged by its centre) of layer k is
//   kBody      within the swept cylinder (distance to the swept centre segment <= radius),
//   kInflated  within radius + robot radius (the vehicle's centre may not go there),
//   risk r     within radius + robot radius + risk_margin(t_k), r falling linearly from 253 to 1
//              with the distance; risk_margin(t) = risk_base_m + risk_growth_mps * max(0, t - s)
//              is the prediction uncertainty growing with the time since the observation (the
//              particle spread of the original SOGM),
//   0          otherwise.
// Static cloud points (zero velocity) occupy every layer: kInflated within the robot radius.
// The grid is a box around a centre: cells outside it are kInflated (not plannable). Obstacles
// spanning the grid's whole height are stored per (x, y) column, others in full 3-D layers.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "spot/core/point_cloud.hpp"
#include "spot/core/tracked_obstacle.hpp"
#include "spot/core/types.hpp"

namespace spot::sogm {

// Integer voxel coordinates.
using Voxel = std::array<int, 3>;

// Cell values of the grid.
inline constexpr std::uint8_t kBody = 255;
inline constexpr std::uint8_t kInflated = 254;
inline constexpr std::uint8_t kMaxRisk = 253;

// Options of the spatio-temporal occupancy grid.
struct StOccupancyOptions {
  // Voxel edge [m].
  double resolution_m = 0.1;
  // Time between layers [s].
  double time_step_s = 0.2;
  // Prediction horizon [s].
  double horizon_s = 5.0;
  // Vehicle radius [m].
  double robot_radius_m = 0.3;
  // Risk halo beyond the inflation at t0 [m] and its growth with prediction time [m/s].
  double risk_base_m = 0.1;
  double risk_growth_mps = 0.06;
  // Half-size of the grid box in x and y around its centre [m].
  double half_extent_xy_m = 7.0;
};

// A predicted occupancy grid (immutable after construction).
class StOccupancyGrid {
 public:
  StOccupancyGrid() = default;
  // Predict from tracked boxes observed at time observed_s (PlanRequest: cloud.stamp_s) and the
  // static points of a cloud, layers from time t0, over a box of half_extent_xy_m around `center`
  // in x-y and [z_lo, z_hi] in z.
  StOccupancyGrid(const TrackedObstacles& obstacles, double observed_s, const PointCloud& cloud, double t0_s,
                  const Vec3& center, double z_lo_m, double z_hi_m, const StOccupancyOptions& options = {});

  // Value of voxel v in layer k (kInflated outside the grid or the horizon).
  std::uint8_t value(const Voxel& v, int k) const;
  // True when the vehicle's centre may not be at v during layer k.
  bool blocked(const Voxel& v, int k) const { return value(v, k) >= kInflated; }
  // Risk of v in layer k in [0, 1] (1 when blocked).
  double risk(const Voxel& v, int k) const { return value(v, k) / double(kMaxRisk); }

  // Voxel containing p.
  Voxel voxel_of(const Vec3& p) const;
  // Centre of voxel v [m].
  Vec3 center_of(const Voxel& v) const;
  // Number of layers K.
  int layers() const { return layers_; }
  // Time of layer k [s].
  double layer_time(int k) const { return t0_ + k * options_.time_step_s; }
  // Voxels per axis.
  const Voxel& dims() const { return dims_; }
  // Options in use.
  const StOccupancyOptions& options() const { return options_; }

  // Centres of body voxels on the boundary of the body region (a 6-neighbour is not body) in layers
  // [k0, k1], inside box, plus the static points inside box: obstacles for a corridor [m].
  std::vector<Vec3> obstacle_points(const Aabb& box, int k0, int k1) const;

 private:
  // Construction stages: one tracked obstacle over every layer; the static points (inflated by the
  // robot radius, the same in every layer).
  void add_obstacle(const TrackedObstacle& obstacle);
  void add_static_points(const PointCloud& cloud);

  std::int64_t flat(const Voxel& v, int k) const {
    return ((static_cast<std::int64_t>(k) * dims_[2] + v[2]) * dims_[1] + v[1]) * dims_[0] + v[0];
  }
  bool in_grid(const Voxel& v) const {
    return v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < dims_[0] && v[1] < dims_[1] && v[2] < dims_[2];
  }

  // Dynamic value of an in-grid voxel in layer k (column store, then the 3-D layers if any).
  std::uint8_t dynamic_value(const Voxel& v, int k) const {
    const std::uint8_t c = columns_[(static_cast<std::size_t>(k) * dims_[1] + v[1]) * dims_[0] + v[0]];
    return cells_.empty() ? c : std::max(c, cells_[flat(v, k)]);
  }

  StOccupancyOptions options_;
  double t0_ = 0.0;
  // When the boxes were observed [s].
  double observed_ = 0.0;
  Vec3 origin_ = Vec3::Zero();
  Voxel dims_ = {0, 0, 0};
  int layers_ = 0;
  // Full-height obstacles per (x, y) column and layer (K x nx x ny).
  std::vector<std::uint8_t> columns_;
  // Other obstacles: full 3-D layers (K x cells), empty unless needed.
  std::vector<std::uint8_t> cells_;
  // Static inflation, shared by every layer.
  std::vector<std::uint8_t> static_;
  std::vector<Vec3> static_points_;
};

}  // namespace spot::sogm
