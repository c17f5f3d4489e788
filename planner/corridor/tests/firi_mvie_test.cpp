// FIRI's MVIE (FiriInscribedEllipsoid, as SPOT's and SUPER's code run it): its cost's gradient
// against central differences, and against the exact John ellipsoid of the barrier solver: from an
// inscribed start it never loses volume (L-BFGS only descends, and an inscribed start has no
// penalty), it never exceeds the John ellipsoid by more than its face penalty lets it cross, and
// it crosses a face by at most a small fraction of that face's distance from the interior point.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "spot/corridor/ellipsoid.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

// Largest face crossing of the ellipsoid, each face's in metres divided by its distance from `c`.
double WorstRelativeCrossing(const HPolytope& unit_faces, const Ellipsoid& e, const Vec3& c) {
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < unit_faces.num_faces(); ++i) {
    const Vec3 a = unit_faces.A.row(i).transpose();
    const double crossing = (e.L.transpose() * a).norm() + a.dot(e.center) - unit_faces.b(i);
    worst = std::max(worst, crossing / (unit_faces.b(i) - a.dot(c)));
  }
  return worst;
}

TEST(FiriMvie, CostGradientMatchesCentralDifferences) {
  Rng rng(5);
  const double mu = 1e-2, weight = 1e3;
  int cubic = 0, linear = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd x(9);
    for (int k = 0; k < 9; ++k) x(k) = rng.uniform(-0.3, 0.3);
    for (int k = 3; k < 6; ++k) x(k) = rng.uniform(0.5, 0.9) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
    Mat3 L = Mat3::Zero();
    L(0, 0) = x(3) * x(3);
    L(1, 1) = x(4) * x(4);
    L(2, 2) = x(5) * x(5);
    L(1, 0) = x(6);
    L(2, 1) = x(7);
    L(2, 0) = x(8);
    // Faces whose violation |L^T a| + a p - 1 is chosen: inside, in the cubic part (0, mu), beyond.
    Eigen::Matrix<double, Eigen::Dynamic, 3> a(12, 3);
    for (int i = 0; i < 12; ++i) {
      const Vec3 n = test::RandomUnit(rng);
      const double support = (L.transpose() * n).norm() + n.dot(x.head<3>());
      const double target = i % 3 == 0 ? 1.0 - 0.3 : i % 3 == 1 ? 1.0 + mu * rng.uniform(0.05, 0.95) : 1.0 + 0.5;
      if (!(support > 0.05)) {
        a.row(i) = 0.1 * n.transpose();
        continue;
      }
      a.row(i) = (target / support) * n.transpose();
      cubic += i % 3 == 1;
      linear += i % 3 == 2;
    }
    Eigen::VectorXd g, scratch;
    firi_detail::Cost(a, mu, weight, x, &g);
    for (int k = 0; k < 9; ++k) {
      const double h = 1e-7;
      Eigen::VectorXd xp = x, xm = x;
      xp(k) += h;
      xm(k) -= h;
      const double numeric =
          (firi_detail::Cost(a, mu, weight, xp, &scratch) - firi_detail::Cost(a, mu, weight, xm, &scratch)) / (2 * h);
      EXPECT_NEAR(g(k), numeric, 1e-5 * (1.0 + std::abs(numeric))) << "trial " << trial << " entry " << k;
    }
  }
  EXPECT_GT(cubic, 100);
  EXPECT_GT(linear, 100);
}

TEST(FiriMvie, FromAnInscribedStartItGainsVolumeUpToTheJohnEllipsoidAndBarelyCrossesAFace) {
  Rng rng(3);
  double mean_ratio = 0.0;
  const int trials = 60;
  for (int trial = 0; trial < trials; ++trial) {
    const HPolytope p = test::RandomPolytope(rng, 12).normalized();
    const MvieResult john = MaxVolumeInscribedEllipsoid(p);
    ASSERT_EQ(john.status, MvieStatus::kSuccess);
    const ChebyshevResult cheb = ChebyshevCenter(p, MvieOptions{1e-3, 8.0, 50, 40});
    // Starts as CIRI's rounds give them: the John ellipsoid shrunk and shifted (inside), or a
    // small ball at an interior point.
    Ellipsoid start;
    const double shrink = rng.uniform(0.3, 0.9);
    if (trial % 2 == 0) {
      start.center = john.ellipsoid.center;
      start.L = shrink * john.ellipsoid.L;
    } else {
      start.center = cheb.center;
      start.L = Mat3::Identity() * shrink * cheb.radius_m;
    }
    ASSERT_LT(WorstRelativeCrossing(p, start, cheb.center), 0.0) << "trial " << trial;
    const MvieResult firi = FiriInscribedEllipsoid(p, start);
    ASSERT_EQ(firi.status, MvieStatus::kSuccess) << "trial " << trial;
    const double ratio = firi.ellipsoid.volume() / john.ellipsoid.volume();
    EXPECT_GE(firi.ellipsoid.volume(), start.volume()) << "trial " << trial;
    EXPECT_LE(ratio, 1.01) << "trial " << trial;
    EXPECT_LT(WorstRelativeCrossing(p, firi.ellipsoid, cheb.center), 2e-3) << "trial " << trial;
    mean_ratio += ratio / trials;
  }
  // The loose stop (a 1 % decrease over 3 iterations) ends short of the John ellipsoid from such
  // starts (0.73 of its volume on average here, 0.33 at worst), but far from the start.
  EXPECT_GT(mean_ratio, 0.6);
}

// A box from its inscribed ball. The box's Chebyshev LP has a whole rectangle of optimal centres
// (y = 0.5, x in [0.5, 1.5], z in [0.5, 3.5]); the exact LP returns one of its corners, as SDLP
// does in FIRI's code, and the faces' scaling by their slack there makes FIRI's loose stop (delta
// 1e-2 over 3 iterations) end early: SUPER's own mvie.cpp with SDLP, run on this box outside the
// project (docs/deviations.md "FIRI's interior point and the informed samples"), stops at semi-axes whose product is 0.5007,
// and so do we. With a tight stop both reach the John ellipsoid, the semi-axes (1, 0.5, 2) at the
// box's centre (closed form).
TEST(FiriMvie, ABoxFromItsInscribedBallGrowsTowardItsHalfSides) {
  const HPolytope box = HPolytope::FromAabb(Aabb{Vec3(0, 0, 0), Vec3(2, 1, 4)});
  Ellipsoid start;
  start.center = Vec3(1, 0.5, 2);
  start.L = Mat3::Identity() * 0.45;
  const MvieResult r = FiriInscribedEllipsoid(box, start);
  ASSERT_EQ(r.status, MvieStatus::kSuccess);
  const double product = std::abs(r.ellipsoid.L.determinant());
  EXPECT_NEAR(product, 0.5007, 0.01);  // SUPER's code: 0.500692
  EXPECT_GT(r.ellipsoid.volume(), 5.0 * start.volume());
  MvieOptions tight;
  tight.firi_delta = 1e-8;
  tight.firi_past = 3;
  tight.firi_max_iterations = 20000;
  const MvieResult t = FiriInscribedEllipsoid(box, start, tight);
  ASSERT_TRUE(t.status == MvieStatus::kSuccess || t.status == MvieStatus::kIterationLimit) << to_string(t.status);
  // The smoothed penalty lets a face be crossed by about the smoothing width (1e-2).
  const Mat3 shape = t.ellipsoid.L * t.ellipsoid.L.transpose();
  EXPECT_NEAR(std::sqrt(shape(0, 0)), 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(shape(1, 1)), 0.5, 0.02);
  EXPECT_NEAR(std::sqrt(shape(2, 2)), 2.0, 0.03);
  EXPECT_LT((t.ellipsoid.center - Vec3(1, 0.5, 2)).norm(), 0.03);
}

TEST(FiriMvie, EmptyPolytopesAndNonFiniteStartsAreReported) {
  HPolytope p = HPolytope::FromAabb(Aabb{Vec3(-1, -1, -1), Vec3(1, 1, 1)});
  Ellipsoid start;
  start.L = 0.5 * Mat3::Identity();
  Ellipsoid bad = start;
  bad.L(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FiriInscribedEllipsoid(p, bad).status, MvieStatus::kNumericalFailure);
  p.add_halfspace(Vec3(1, 0, 0), -0.5);
  p.add_halfspace(Vec3(-1, 0, 0), -0.5);  // x <= -0.5 and x >= 0.5
  EXPECT_EQ(FiriInscribedEllipsoid(p, start).status, MvieStatus::kEmptyPolytope);
}

}  // namespace
}  // namespace spot
