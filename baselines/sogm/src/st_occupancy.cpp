// Spatio-temporal occupancy prediction. Each obstacle is rasterised column by column: a vertical
// cylinder's occupancy does not change along z inside its extent, so one 2-D distance per (x, y)
// column and layer decides the whole column (the cost is footprint x layers, not volume x layers).
#include "spot/sogm/st_occupancy.hpp"

#include <algorithm>
#include <cmath>

namespace spot::sogm {
namespace {

// Distance from q to segment a-b in the plane.
double SegmentDistance2(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - q).norm();
}

}  // namespace

StOccupancyGrid::StOccupancyGrid(const TrackedObstacles& obstacles, double observed_s, const PointCloud& cloud,
                                 double t0_s, const Vec3& center, double z_lo_m, double z_hi_m,
                                 const StOccupancyOptions& options)
    : options_(options), t0_(t0_s), observed_(observed_s) {
  const double res = options_.resolution_m;
  const double h = options_.half_extent_xy_m;
  origin_ = Vec3(std::floor((center.x() - h) / res) * res, std::floor((center.y() - h) / res) * res,
                 std::floor(z_lo_m / res) * res);
  dims_ = {static_cast<int>(std::ceil(2 * h / res)) + 1, static_cast<int>(std::ceil(2 * h / res)) + 1,
           std::max(1, static_cast<int>(std::ceil((z_hi_m - origin_.z()) / res)))};
  layers_ = static_cast<int>(std::lround(options_.horizon_s / options_.time_step_s)) + 1;
  const std::int64_t per_layer = static_cast<std::int64_t>(dims_[0]) * dims_[1] * dims_[2];
  columns_.assign(static_cast<std::size_t>(dims_[0]) * dims_[1] * layers_, 0);
  static_.assign(per_layer, 0);
  for (const TrackedObstacle& ob : obstacles) add_obstacle(ob);
  add_static_points(cloud);
}

// One tracked obstacle swept over every layer (full-height prisms into the column store, others
// into the 3-D layers).
void StOccupancyGrid::add_obstacle(const TrackedObstacle& ob) {
  const double res = options_.resolution_m;
  const std::int64_t per_layer = static_cast<std::int64_t>(dims_[0]) * dims_[1] * dims_[2];
  const double grid_z_lo = origin_.z(), grid_z_hi = origin_.z() + dims_[2] * res;
  const double dt = options_.time_step_s;
  const double rr = options_.robot_radius_m;
  const double radius = 0.5 * std::min(ob.size.x(), ob.size.y());
  const int z0 = std::max(0, static_cast<int>(std::floor((ob.center.z() - 0.5 * ob.size.z() - rr - origin_.z()) / res)));
  const int z1 = std::min(dims_[2] - 1, static_cast<int>(std::floor((ob.center.z() + 0.5 * ob.size.z() + rr - origin_.z()) / res)));
  if (z0 > z1) return;
  // Prisms covering the grid's whole height (every cylinder of the benchmark) are stored once
  // per (x, y) column; others go to the full 3-D layers, allocated on first use.
  const bool full_height = ob.center.z() - 0.5 * ob.size.z() <= grid_z_lo && ob.center.z() + 0.5 * ob.size.z() >= grid_z_hi;
  if (!full_height && cells_.empty()) cells_.assign(per_layer * layers_, 0);
  const Vec2 c0 = ob.center.head<2>();
  const Vec2 v = ob.velocity.head<2>();
  // Times since the boxes' observation: the boxes are the tracker's at the last scan, which is
  // older than t0 (up to a sensor period plus the planning latency), so layer k's centre is
  // c0 + (t0 + k dt - observed) v, and the prediction's uncertainty has grown since the scan.
  const double age0 = t0_ - observed_;
  for (int k = 0; k < layers_; ++k) {
    const double tk = k * dt;
    const Vec2 a = c0 + v * (age0 + std::max(0.0, tk - 0.5 * dt));
    const Vec2 b = c0 + v * (age0 + tk + 0.5 * dt);
    const double halo = options_.risk_base_m + options_.risk_growth_mps * std::max(0.0, age0 + tk);
    const double reach = radius + rr + halo;
    const int x0 = std::max(0, static_cast<int>(std::floor((std::min(a.x(), b.x()) - reach - origin_.x()) / res)));
    const int x1 = std::min(dims_[0] - 1, static_cast<int>(std::floor((std::max(a.x(), b.x()) + reach - origin_.x()) / res)));
    const int y0 = std::max(0, static_cast<int>(std::floor((std::min(a.y(), b.y()) - reach - origin_.y()) / res)));
    const int y1 = std::min(dims_[1] - 1, static_cast<int>(std::floor((std::max(a.y(), b.y()) + reach - origin_.y()) / res)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vec2 q(origin_.x() + (x + 0.5) * res, origin_.y() + (y + 0.5) * res);
        const double d = SegmentDistance2(q, a, b);
        if (d > reach) continue;
        if (full_height) {
          std::uint8_t val;
          if (d <= radius) val = kBody;
          else if (d <= radius + rr) val = kInflated;
          else val = static_cast<std::uint8_t>(std::clamp(
                   1.0 + (kMaxRisk - 1.0) * (reach - d) / std::max(halo, 1e-9), 1.0, double(kMaxRisk)));
          auto& cell = columns_[(static_cast<std::size_t>(k) * dims_[1] + y) * dims_[0] + x];
          cell = std::max(cell, val);
          continue;
        }
        for (int z = z0; z <= z1; ++z) {
          // The z extent: body inside the box's height, inflation/risk by distance beyond it.
          const double zc = origin_.z() + (z + 0.5) * res;
          const double dz = std::max(0.0, std::abs(zc - ob.center.z()) - 0.5 * ob.size.z());
          const double dist = dz > 0.0 ? std::hypot(std::max(0.0, d - radius), dz) + radius : d;
          std::uint8_t val;
          if (dist <= radius) val = kBody;
          else if (dist <= radius + rr) val = kInflated;
          else if (dist <= reach) val = static_cast<std::uint8_t>(std::clamp(
                       1.0 + (kMaxRisk - 1.0) * (reach - dist) / std::max(halo, 1e-9), 1.0, double(kMaxRisk)));
          else continue;
          auto& cell = cells_[flat({x, y, z}, k)];
          cell = std::max(cell, val);
        }
      }
  }
}

void StOccupancyGrid::add_static_points(const PointCloud& cloud) {
  const double res = options_.resolution_m;
  const double rr = options_.robot_radius_m;
  // Static points: inflate by the robot radius into every layer.
  const int rc = static_cast<int>(std::ceil(rr / res));
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_dynamic(i)) continue;
    const Vec3& p = cloud.points[i];
    const Voxel c = voxel_of(p);
    if (c[0] < -rc || c[1] < -rc || c[2] < -rc || c[0] >= dims_[0] + rc || c[1] >= dims_[1] + rc ||
        c[2] >= dims_[2] + rc)
      continue;
    static_points_.push_back(p);
    for (int z = c[2] - rc; z <= c[2] + rc; ++z)
      for (int y = c[1] - rc; y <= c[1] + rc; ++y)
        for (int x = c[0] - rc; x <= c[0] + rc; ++x) {
          const Voxel n = {x, y, z};
          if (!in_grid(n) || (center_of(n) - p).norm() > rr) continue;
          static_[flat(n, 0)] = kInflated;
        }
  }
}

Voxel StOccupancyGrid::voxel_of(const Vec3& p) const {
  const double inv = 1.0 / options_.resolution_m;
  return {static_cast<int>(std::floor((p.x() - origin_.x()) * inv)),
          static_cast<int>(std::floor((p.y() - origin_.y()) * inv)),
          static_cast<int>(std::floor((p.z() - origin_.z()) * inv))};
}

Vec3 StOccupancyGrid::center_of(const Voxel& v) const {
  return origin_ + options_.resolution_m * Vec3(v[0] + 0.5, v[1] + 0.5, v[2] + 0.5);
}

std::uint8_t StOccupancyGrid::value(const Voxel& v, int k) const {
  if (!in_grid(v) || k < 0 || k >= layers_) return kInflated;
  return std::max(dynamic_value(v, k), static_[flat(v, 0)]);
}

std::vector<Vec3> StOccupancyGrid::obstacle_points(const Aabb& box, int k0, int k1) const {
  std::vector<Vec3> out;
  const Voxel lo = voxel_of(box.lo), hi = voxel_of(box.hi);
  k0 = std::max(0, k0);
  k1 = std::min(layers_ - 1, k1);
  static constexpr int kN[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int x0 = std::max(0, lo[0]), x1 = std::min(dims_[0] - 1, hi[0]);
  const int y0 = std::max(0, lo[1]), y1 = std::min(dims_[1] - 1, hi[1]);
  const int z0 = std::max(0, lo[2]), z1 = std::min(dims_[2] - 1, hi[2]);
  // Column store only (every obstacle spans the height): a voxel's value is its column's, so a
  // body voxel is on the boundary when its column is (a side neighbour outside the grid or not
  // body) or it is in the bottom or top layer of voxels. Classified once per column, emitted in
  // the same (k, z, y, x) order as the general loop below.
  std::vector<std::uint8_t> tag;  // per column of the box: 0 not body, 1 body inside, 2 boundary
  for (int k = k0; k <= k1; ++k) {
    if (cells_.empty() && x0 <= x1 && y0 <= y1) {
      const int w = x1 - x0 + 1;
      tag.assign(static_cast<std::size_t>(w) * (y1 - y0 + 1), 0);
      auto body = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < dims_[0] && y < dims_[1] && dynamic_value({x, y, 0}, k) == kBody;
      };
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          if (body(x, y))
            tag[static_cast<std::size_t>(y - y0) * w + (x - x0)] =
                body(x + 1, y) && body(x - 1, y) && body(x, y + 1) && body(x, y - 1) ? 1 : 2;
      for (int z = z0; z <= z1; ++z) {
        const bool cap = z == 0 || z == dims_[2] - 1;
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const std::uint8_t t = tag[static_cast<std::size_t>(y - y0) * w + (x - x0)];
            if (t == 2 || (t == 1 && cap)) out.push_back(center_of({x, y, z}));
          }
      }
      continue;
    }
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          if (dynamic_value({x, y, z}, k) != kBody) continue;
          bool boundary = false;
          for (const auto& o : kN) {
            const Voxel n = {x + o[0], y + o[1], z + o[2]};
            if (!in_grid(n) || dynamic_value(n, k) != kBody) { boundary = true; break; }
          }
          if (boundary) out.push_back(center_of({x, y, z}));
        }
  }
  for (const Vec3& p : static_points_)
    if (box.contains(p)) out.push_back(p);
  return out;
}

}  // namespace spot::sogm
