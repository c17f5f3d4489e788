// PCL KdTreeFLANN behind the StaticIndex interface. The only file that includes PCL.
// FLANN works in float: distances carry ~1e-7 relative error; the returned point is the stored
// double-precision point, and the distance is recomputed from it in double.
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <utility>

#include "spot/collision/static_index.hpp"

namespace spot {

namespace {

class PclIndex final : public StaticIndex {
 public:
  explicit PclIndex(std::vector<Vec3> points) : points_(std::move(points)) {
    if (points_.empty()) return;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->points.reserve(points_.size());
    for (const Vec3& p : points_) {
      cloud->points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z()));
    }
    cloud->width = static_cast<std::uint32_t>(cloud->points.size());
    cloud->height = 1;
    cloud->is_dense = true;
    tree_.setInputCloud(cloud);
  }
  NearestPoint nearest(const Vec3& q) const override {
    NearestPoint r;
    if (points_.empty()) return r;
    const pcl::PointXYZ qp(static_cast<float>(q.x()), static_cast<float>(q.y()),
                           static_cast<float>(q.z()));
    // nearestKSearch is const in PCL 1.13; buffers are per call (queries stay thread-safe).
    pcl::Indices idx(1);
    std::vector<float> d2(1);
    if (tree_.nearestKSearch(qp, 1, idx, d2) < 1) return r;
    r.found = true;
    r.point = points_[static_cast<std::size_t>(idx[0])];
    r.distance_m = (r.point - q).norm();
    return r;
  }
  std::size_t size() const override { return points_.size(); }
  StaticIndexBackend backend() const override { return StaticIndexBackend::kPcl; }

 private:
  std::vector<Vec3> points_;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
};

}  // namespace

// Factory used by MakeStaticIndex (static_index.cpp).
std::unique_ptr<StaticIndex> MakePclStaticIndex(std::vector<Vec3> points) {
  return std::make_unique<PclIndex>(std::move(points));
}

}  // namespace spot
