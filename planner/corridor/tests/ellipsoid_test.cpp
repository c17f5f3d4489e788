// MVIE and Chebyshev centre against closed forms (box, regular simplex) and affine equivariance.
#include <gtest/gtest.h>

#include <Eigen/QR>

#include "spot/corridor/ellipsoid.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

Mat3 Shape(const Ellipsoid& e) { return e.L * e.L.transpose(); }

// The polytope {x : A M^-1 (x - t) <= b}, i.e. the image of p under x -> M x + t.
HPolytope AffineImage(const HPolytope& p, const Mat3& m, const Vec3& t) {
  HPolytope out;
  const Mat3 minv = m.inverse();
  out.A = p.A * minv;
  out.b = p.b + out.A * t;
  return out;
}

TEST(Mvie, BoxGivesAxisAlignedEllipsoidWithHalfSides) {
  const HPolytope box = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(2, 1, 4)});
  const MvieResult r = MaxVolumeInscribedEllipsoid(box);
  ASSERT_EQ(r.status, MvieStatus::kSuccess);
  EXPECT_LT((r.ellipsoid.center - Vec3(1, 0.5, 2)).norm(), 1e-6);
  EXPECT_LT((Shape(r.ellipsoid) - Vec3(1, 0.25, 4).asDiagonal().toDenseMatrix()).norm(), 1e-6);
}

TEST(Mvie, RotatedBoxGivesRotatedEllipsoid) {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 rot = Eigen::Quaterniond{rng.normal(), rng.normal(), rng.normal(), rng.normal()}.normalized().toRotationMatrix();
    const Vec3 half{rng.uniform(0.2, 3), rng.uniform(0.2, 3), rng.uniform(0.2, 3)};
    const Vec3 t{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const HPolytope box = AffineImage(HPolytope::FromAabb(Aabb{-half, half}), rot, t);
    const MvieResult r = MaxVolumeInscribedEllipsoid(box);
    ASSERT_EQ(r.status, MvieStatus::kSuccess);
    const Mat3 expected = rot * half.cwiseAbs2().asDiagonal() * rot.transpose();
    EXPECT_LT((r.ellipsoid.center - t).norm(), 1e-6);
    EXPECT_LT((Shape(r.ellipsoid) - expected).norm(), 1e-6 * expected.norm());
  }
}

// Regular tetrahedron with circumradius 1 around the origin: faces at distance 1/3.
HPolytope RegularSimplex() {
  const Vec3 v[4] = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  HPolytope p;
  for (int i = 0; i < 4; ++i) p.add_halfspace(-v[i].normalized(), 1.0 / 3.0);  // face opposite v[i]
  return p;
}

TEST(Mvie, RegularSimplexGivesInsphere) {
  const MvieResult r = MaxVolumeInscribedEllipsoid(RegularSimplex());
  ASSERT_EQ(r.status, MvieStatus::kSuccess);
  EXPECT_LT(r.ellipsoid.center.norm(), 1e-6);
  EXPECT_LT((Shape(r.ellipsoid) - Mat3::Identity() / 9.0).norm(), 1e-6);
}

TEST(Mvie, AffineImageOfSimplexGivesImageOfInsphere) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Mat3 m;
    for (int i = 0; i < 9; ++i) m(i) = rng.uniform(-2, 2);
    if (std::abs(m.determinant()) < 0.2) continue;
    const Vec3 t{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)};
    const MvieResult r = MaxVolumeInscribedEllipsoid(AffineImage(RegularSimplex(), m, t));
    ASSERT_EQ(r.status, MvieStatus::kSuccess);
    const Mat3 expected = m * m.transpose() / 9.0;
    EXPECT_LT((r.ellipsoid.center - t).norm(), 1e-5);
    EXPECT_LT((Shape(r.ellipsoid) - expected).norm(), 1e-5 * expected.norm());
  }
}

TEST(Mvie, EllipsoidIsInsideRandomPolytopesAndAffineEquivariant) {
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const HPolytope p = test::RandomPolytope(rng, 12).normalized();
    const MvieResult r = MaxVolumeInscribedEllipsoid(p);
    ASSERT_EQ(r.status, MvieStatus::kSuccess);
    for (int i = 0; i < p.num_faces(); ++i) {  // support function <= offset
      const Vec3 a = p.A.row(i).transpose();
      EXPECT_LE((r.ellipsoid.L.transpose() * a).norm() + a.dot(r.ellipsoid.center), p.b(i) + 1e-9);
    }
    const Mat3 m = Vec3(2.0, 0.5, 1.5).asDiagonal();
    const Vec3 t(1, -2, 3);
    const MvieResult rm = MaxVolumeInscribedEllipsoid(AffineImage(p, m, t));
    ASSERT_EQ(rm.status, MvieStatus::kSuccess);
    EXPECT_NEAR(rm.ellipsoid.volume(), r.ellipsoid.volume() * m.determinant(), 1e-5 * rm.ellipsoid.volume());
    EXPECT_LT((rm.ellipsoid.center - (m * r.ellipsoid.center + t)).norm(), 1e-4);
  }
}

TEST(Chebyshev, CubeGivesCentreAndHalfSide) {
  const ChebyshevResult r = ChebyshevCenter(HPolytope::FromAabb(Aabb{Vec3(1, 2, 3), Vec3(3, 4, 5)}));
  ASSERT_EQ(r.status, MvieStatus::kSuccess);
  EXPECT_LT((r.center - Vec3(2, 3, 4)).norm(), 1e-6);
  EXPECT_NEAR(r.radius_m, 1.0, 1e-8);
}

TEST(Chebyshev, SimplexGivesInradius) {
  const ChebyshevResult r = ChebyshevCenter(RegularSimplex());
  ASSERT_EQ(r.status, MvieStatus::kSuccess);
  EXPECT_NEAR(r.radius_m, 1.0 / 3.0, 1e-8);
  EXPECT_LT(r.center.norm(), 1e-6);
}

TEST(Chebyshev, DisjointHalfSpacesAreReportedEmpty) {
  HPolytope p = HPolytope::FromAabb(Aabb{Vec3(-1, -1, -1), Vec3(1, 1, 1)});
  p.add_halfspace(Vec3(1, 0, 0), -0.5);
  p.add_halfspace(Vec3(-1, 0, 0), -0.5);  // x <= -0.5 and x >= 0.5
  EXPECT_EQ(ChebyshevCenter(p).status, MvieStatus::kEmptyPolytope);
  EXPECT_EQ(MaxVolumeInscribedEllipsoid(p).status, MvieStatus::kEmptyPolytope);
}

}  // namespace
}  // namespace spot
