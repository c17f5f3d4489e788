// Voxel downsampling of a segmented cloud for the clearance map (the spatio-temporal hash grid
// propagates every dynamic point to every time bin, so its build cost is points x bins).
// One point is kept per (voxel, label): the first in cloud order (deterministic). Every dropped
// point lies within voxel_m sqrt(3) of a kept point of the same obstacle, which bounds the error
// of a clearance query; the corridor (the geometric guarantee) is still built from the full cloud.
#pragma once

#include "spot/core/point_cloud.hpp"

namespace spot {

// The downsampled cloud (same stamp); voxel_m <= 0 returns a copy.
PointCloud DownsampleCloud(const PointCloud& cloud, double voxel_m);

}  // namespace spot
