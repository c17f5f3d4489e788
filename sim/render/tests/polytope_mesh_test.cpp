// Vertex enumeration against closed-form volumes and an independent Monte-Carlo estimate.
#include <gtest/gtest.h>

#include <cmath>

#include "spot/core/rng.hpp"
#include "spot/render/polytope_mesh.hpp"

namespace spot::render {
namespace {

HPolytope UnitCube() {
  Aabb box;
  box.lo = Vec3::Zero();
  box.hi = Vec3::Ones();
  return HPolytope::FromAabb(box);
}

TEST(PolytopeMesh, CubeHasEightVerticesAndSixQuads) {
  const PolytopeMesh m = BuildPolytopeMesh(UnitCube());
  EXPECT_EQ(m.vertices.size(), 8u);
  ASSERT_EQ(m.faces.size(), 6u);
  for (const PolytopeFace& f : m.faces) {
    EXPECT_EQ(f.vertices.size(), 4u);
    // Counter-clockwise seen from outside: the polygon's area vector points along the normal.
    const Vec3 area = (f.vertices[1] - f.vertices[0]).cross(f.vertices[2] - f.vertices[0]);
    EXPECT_GT(area.dot(f.normal), 0.0);
  }
  EXPECT_NEAR(MeshVolume(m), 1.0, 1e-12);
}

TEST(PolytopeMesh, CutCubeAndSimplexMatchClosedFormVolumes) {
  // Cube cut by x + y + z <= 1.5: by the symmetry x -> 1 - x the cut halves the cube.
  HPolytope cut = UnitCube();
  cut.add_halfspace(Vec3(1, 1, 1), 1.5);
  PolytopeMesh m = BuildPolytopeMesh(cut);
  EXPECT_EQ(m.vertices.size(), 10u);  // 4 corners with x + y + z <= 1 survive, 6 on the hexagonal cut
  EXPECT_EQ(m.faces.size(), 7u);
  EXPECT_NEAR(MeshVolume(m), 0.5, 1e-12);

  // Simplex x, y, z >= 0, x + y + z <= 1 (un-normalised rows, on purpose): volume 1/6.
  HPolytope simplex;
  simplex.add_halfspace(Vec3(-2, 0, 0), 0);
  simplex.add_halfspace(Vec3(0, -3, 0), 0);
  simplex.add_halfspace(Vec3(0, 0, -1), 0);
  simplex.add_halfspace(Vec3(5, 5, 5), 5);
  m = BuildPolytopeMesh(simplex);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.faces.size(), 4u);
  EXPECT_NEAR(MeshVolume(m), 1.0 / 6.0, 1e-12);
}

TEST(PolytopeMesh, RandomPolytopeVolumeMatchesMonteCarlo) {
  // Random tangent planes of a unit sphere around c, plus redundant and duplicate planes.
  Rng rng(11);
  const Vec3 c(3, -1, 2);
  HPolytope p;
  for (int i = 0; i < 24; ++i) {
    const Vec3 n = Vec3{rng.normal(), rng.normal(), rng.normal()}.normalized();
    p.add_halfspace(n, n.dot(c) + 1.0);
  }
  p.add_halfspace(Vec3(1, 0, 0), c.x() + 50.0);  // redundant
  p.add_halfspace(p.A.row(0).transpose() * 3.0, p.b[0] * 3.0);  // duplicate of row 0, scaled
  const PolytopeMesh m = BuildPolytopeMesh(p);
  ASSERT_FALSE(m.empty());
  for (const Vec3& v : m.vertices) EXPECT_TRUE(p.contains(v, 1e-7));
  // Bounding box of the vertices encloses the polytope (it is their convex hull).
  Vec3 lo = m.vertices[0], hi = m.vertices[0];
  for (const Vec3& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const int n = 200000;
  int inside = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 x{rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z())};
    if (p.contains(x)) ++inside;
  }
  const double box_volume = (hi - lo).prod();
  const double mc = box_volume * inside / n;
  // Binomial standard error of the estimate; 5 sigma.
  const double frac = static_cast<double>(inside) / n;
  const double sigma = box_volume * std::sqrt(frac * (1.0 - frac) / n);
  EXPECT_NEAR(MeshVolume(m), mc, 5.0 * sigma);
  EXPECT_GT(MeshVolume(m), 4.0 / 3.0 * 3.14159 * 0.999);  // contains the unit sphere
  // Every face polygon lies on its plane and is convex (consecutive turns agree with the normal).
  for (const PolytopeFace& f : m.faces) {
    const std::size_t k = f.vertices.size();
    for (std::size_t i = 0; i < k; ++i) {
      const Vec3 e0 = f.vertices[(i + 1) % k] - f.vertices[i];
      const Vec3 e1 = f.vertices[(i + 2) % k] - f.vertices[(i + 1) % k];
      EXPECT_GE(e0.cross(e1).dot(f.normal), -1e-9);
    }
  }
}

TEST(PolytopeMesh, EmptyAndFlatPolytopesGiveNoFaces) {
  HPolytope empty = UnitCube();
  empty.add_halfspace(Vec3(1, 0, 0), -1.0);  // x <= -1 contradicts x >= 0
  EXPECT_TRUE(BuildPolytopeMesh(empty).empty());
  HPolytope flat = UnitCube();
  flat.add_halfspace(Vec3(0, 0, 1), 0.0);  // z <= 0 with z >= 0: a square, no volume
  EXPECT_TRUE(BuildPolytopeMesh(flat).empty());
  EXPECT_TRUE(BuildPolytopeMesh(HPolytope()).empty());
  HPolytope nan = UnitCube();
  nan.add_halfspace(Vec3(std::nan(""), 0, 0), 1.0);
  EXPECT_TRUE(BuildPolytopeMesh(nan).empty());
}

}  // namespace
}  // namespace spot::render
