#include "spot/spot/cloud_filter.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace spot {

namespace {

struct VoxelKey {
  std::int64_t cell;
  std::int32_t label;
  bool operator==(const VoxelKey& o) const { return cell == o.cell && label == o.label; }
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.cell) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.label)) + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

}  // namespace

PointCloud DownsampleCloud(const PointCloud& cloud, double voxel_m) {
  if (!(voxel_m > 0.0)) return cloud;
  PointCloud out;
  out.stamp_s = cloud.stamp_s;
  out.reserve(cloud.size());
  std::unordered_set<VoxelKey, VoxelKeyHash> seen;
  seen.reserve(cloud.size() * 2);
  const double inv = 1.0 / voxel_m;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3& p = cloud.points[i];
    if (!p.allFinite()) continue;
    // 21 bits per axis (+-1e6 voxels) packed into one key; floor keeps negative cells apart.
    const std::int64_t ix = static_cast<std::int64_t>(std::floor(p.x() * inv)) & 0x1FFFFF;
    const std::int64_t iy = static_cast<std::int64_t>(std::floor(p.y() * inv)) & 0x1FFFFF;
    const std::int64_t iz = static_cast<std::int64_t>(std::floor(p.z() * inv)) & 0x1FFFFF;
    const VoxelKey key{(ix << 42) | (iy << 21) | iz, cloud.labels[i]};
    if (seen.insert(key).second) out.push_back(p, cloud.velocities[i], cloud.labels[i]);
  }
  return out;
}

}  // namespace spot
