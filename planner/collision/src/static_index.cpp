// Static nearest-neighbour indices: nanoflann (hot path) and brute force (oracle).
// The PCL implementation lives in static_index_pcl.cpp so that PCL headers stay in one file.
#include "spot/collision/static_index.hpp"

#include <nanoflann.hpp>

#include <limits>
#include <utility>

namespace spot {

// Defined in static_index_pcl.cpp.
std::unique_ptr<StaticIndex> MakePclStaticIndex(std::vector<Vec3> points);

const char* to_string(StaticIndexBackend b) {
  switch (b) {
    case StaticIndexBackend::kNanoflann: return "nanoflann";
    case StaticIndexBackend::kPcl: return "pcl";
    case StaticIndexBackend::kBruteForce: return "brute_force";
  }
  return "unknown";
}

namespace {

// A linear scan: exact, O(n) per query; the reference every other index is tested against.
class BruteForceIndex final : public StaticIndex {
 public:
  explicit BruteForceIndex(std::vector<Vec3> points) : points_(std::move(points)) {}
  NearestPoint nearest(const Vec3& q) const override {
    NearestPoint r;
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& p : points_) {
      const double d2 = (p - q).squaredNorm();
      if (d2 < best) {
        best = d2;
        r.point = p;
        r.found = true;
      }
    }
    if (r.found) r.distance_m = std::sqrt(best);
    return r;
  }
  std::size_t size() const override { return points_.size(); }
  StaticIndexBackend backend() const override { return StaticIndexBackend::kBruteForce; }

 private:
  std::vector<Vec3> points_;
};

// nanoflann dataset adaptor over a vector of Eigen points.
struct VecCloud {
  const std::vector<Vec3>* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const { return false; }
};

// nanoflann result set for "nearest within a radius": the search prunes at the cap from the start.
struct CappedNearest {
  explicit CappedNearest(double cap2) : best2(cap2) {}
  double best2;
  bool addPoint(double d2, std::uint32_t /*index*/) {
    if (d2 < best2) best2 = d2;
    return true;
  }
  double worstDist() const { return best2; }
  bool full() const { return true; }
  std::size_t size() const { return 1; }
};

using NanoTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, VecCloud>,
                                                      VecCloud, 3, std::uint32_t>;

// nanoflann kd-tree in double precision. Leaf size 10: a good query/build trade-off for clouds of
// 1e3-1e6 points (measured in bench/micro/collision_bench.cpp).
class NanoflannIndex final : public StaticIndex {
 public:
  explicit NanoflannIndex(std::vector<Vec3> points) : points_(std::move(points)) {
    cloud_.pts = &points_;
    if (!points_.empty()) {
      tree_ = std::make_unique<NanoTree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    }
  }
  NearestPoint nearest(const Vec3& q) const override {
    NearestPoint r;
    if (!tree_) return r;
    std::uint32_t idx = 0;
    double d2 = std::numeric_limits<double>::infinity();
    nanoflann::KNNResultSet<double, std::uint32_t> result(1);
    result.init(&idx, &d2);
    tree_->findNeighbors(result, q.data(), nanoflann::SearchParams());
    r.found = true;
    r.distance_m = std::sqrt(d2);
    r.point = points_[idx];
    return r;
  }
  double distance_within(const Vec3& q, double cap_m) const override {
    if (!tree_) return cap_m;
    CappedNearest rs(cap_m * cap_m);
    tree_->findNeighbors(rs, q.data(), nanoflann::SearchParams());
    return rs.best2 < cap_m * cap_m ? std::sqrt(rs.best2) : cap_m;
  }
  std::size_t size() const override { return points_.size(); }
  StaticIndexBackend backend() const override { return StaticIndexBackend::kNanoflann; }

 private:
  std::vector<Vec3> points_;
  VecCloud cloud_;
  std::unique_ptr<NanoTree> tree_;
};

}  // namespace

std::unique_ptr<StaticIndex> MakeStaticIndex(StaticIndexBackend backend, std::vector<Vec3> points) {
  switch (backend) {
    case StaticIndexBackend::kPcl: return MakePclStaticIndex(std::move(points));
    case StaticIndexBackend::kBruteForce: return std::make_unique<BruteForceIndex>(std::move(points));
    case StaticIndexBackend::kNanoflann: break;
  }
  return std::make_unique<NanoflannIndex>(std::move(points));
}

}  // namespace spot
