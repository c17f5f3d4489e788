// Cauchy potential field (docs/algorithms.md "Cauchy"): direction, symmetry, closed form, fallback.
#include <gtest/gtest.h>

#include <cmath>

#include "spot/backup/cauchy_field.hpp"
#include "spot/core/rng.hpp"

namespace spot {
namespace {

TrackedObstacle Box(const Vec3& c, double radius_m, const Vec3& v = Vec3::Zero()) {
  TrackedObstacle o;
  o.center = c;
  o.size = Vec3(2 * radius_m + 0.5, 2 * radius_m + 0.5, 5.0);
  o.velocity = v;
  return o;
}

TEST(CauchyField, RadiusIsRecoveredFromTheTrackerBox) {
  EXPECT_NEAR(ObstacleRadiusFromBox(Box(Vec3::Zero(), 0.35), {}), 0.35, 1e-12);
  TrackedObstacle tiny;
  tiny.size = Vec3(0.1, 0.1, 0.1);
  EXPECT_EQ(ObstacleRadiusFromBox(tiny, {}), 0.0);
}

TEST(CauchyField, SingleObstacleEscapePointsAwayFromIt) {
  Rng rng(7);
  for (int k = 0; k < 200; ++k) {
    const Vec3 c{rng.uniform(-5, 5), rng.uniform(-5, 5), 1.5};
    const Vec3 p{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(1, 2)};
    const Vec3 vo{rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0};
    const Vec3 vu{rng.uniform(-1, 1), rng.uniform(-1, 1), 0};
    CauchyFieldOptions reference;  // the unweighted field of docs/algorithms.md "Cauchy"
    reference.approach_weighting = false;
    const Vec3 dir =
        EscapeDirection(p, vu, {Box(c, rng.uniform(0.2, 0.5), vo)}, Vec3(100, 0, 0), reference);
    Vec3 away = p - c;
    away.z() = 0;
    if (away.norm() < 1e-6) continue;
    EXPECT_NEAR(dir.norm(), 1.0, 1e-12);
    EXPECT_EQ(dir.z(), 0.0);
    // a = b: the field is isotropic, so the frame rotation must cancel exactly.
    EXPECT_GT(dir.dot(away.normalized()), 1.0 - 1e-9) << "k=" << k;
  }
}

TEST(CauchyField, ForceMatchesTheClosedFormOfTheIsotropicKernel) {
  const double r = 0.3;
  const double a = 2 * r + 0.5;
  const Vec3 p(1.0, 0.5, 1.5);
  const Vec3 c(2.0, -0.3, 1.0);
  const Vec3 f = CauchyForce(p, Vec3(0.2, 0.1, 0), Box(c, r, Vec3(-0.4, 0.3, 0)));
  Vec3 d = p - c;
  d.z() = 0;
  const double q = 1.0 + d.squaredNorm() / (a * a);
  const Vec3 expected = 5.0 * 2.0 * d / (a * a) / (q * q);
  EXPECT_NEAR((f - expected).norm(), 0.0, 1e-12);
}

TEST(CauchyField, CloserObstaclePushesHarderBeyondThePeak) {
  // |F| = 2 k s / (a^2 (1 + s^2/a^2)^2) decreases for s > a / sqrt(3).
  const TrackedObstacle o = Box(Vec3::Zero(), 0.25);
  const double f1 = CauchyForce(Vec3(1.0, 0, 1), Vec3::Zero(), o).norm();
  const double f2 = CauchyForce(Vec3(2.0, 0, 1), Vec3::Zero(), o).norm();
  const double f4 = CauchyForce(Vec3(4.0, 0, 1), Vec3::Zero(), o).norm();
  EXPECT_GT(f1, f2);
  EXPECT_GT(f2, f4);
}

TEST(CauchyField, MirrorSymmetricLayoutGivesTheMirroredAnswer) {
  const Vec3 p(0, 0, 1.5);
  // Two equal obstacles ahead-left and ahead-right: escape straight back.
  const TrackedObstacles sym = {Box(Vec3(2, 1, 1.5), 0.4, Vec3(-0.3, 0.1, 0)),
                                Box(Vec3(2, -1, 1.5), 0.4, Vec3(-0.3, -0.1, 0))};
  const Vec3 dir = EscapeDirection(p, Vec3(0.5, 0, 0), sym, Vec3(16, 0, 1.5));
  EXPECT_NEAR(dir.x(), -1.0, 1e-12);
  EXPECT_NEAR(dir.y(), 0.0, 1e-12);
  // An asymmetric layout and its mirror image (y -> -y) give mirrored directions.
  const TrackedObstacles left = {Box(Vec3(1.5, 0.7, 1.5), 0.3, Vec3(-0.2, 0.4, 0)),
                                 Box(Vec3(-1, 2, 1.5), 0.5, Vec3(0.1, -0.3, 0))};
  TrackedObstacles right = left;
  for (TrackedObstacle& o : right) {
    o.center.y() = -o.center.y();
    o.velocity.y() = -o.velocity.y();
  }
  const Vec3 dl = EscapeDirection(p, Vec3(0.3, 0.2, 0), left, Vec3(16, 0, 1.5));
  const Vec3 dr = EscapeDirection(p, Vec3(0.3, -0.2, 0), right, Vec3(16, 0, 1.5));
  EXPECT_NEAR(dl.x(), dr.x(), 1e-12);
  EXPECT_NEAR(dl.y(), -dr.y(), 1e-12);
}

TEST(CauchyField, BalancedForcesFallBackToTheGoalDirection) {
  const Vec3 p(3, 0, 1.5);
  const Vec3 goal(3, 10, 1.5);
  // Equal obstacles on both sides along x cancel exactly.
  const TrackedObstacles balanced = {Box(Vec3(4, 0, 1.5), 0.3), Box(Vec3(2, 0, 1.5), 0.3)};
  EXPECT_LT(CauchyForceSum(p, Vec3::Zero(), balanced).norm(), 1e-12);
  const Vec3 dir = EscapeDirection(p, Vec3::Zero(), balanced, goal);
  EXPECT_NEAR((dir - Vec3(0, 1, 0)).norm(), 0.0, 1e-12);
  // No obstacle at all: the goal direction too; goal at p: a defined unit vector.
  EXPECT_NEAR((EscapeDirection(p, Vec3::Zero(), {}, goal) - Vec3(0, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(EscapeDirection(p, Vec3::Zero(), {}, p).norm(), 1.0, 1e-12);
}

TEST(CauchyField, AnisotropicAxesFollowTheRelativeVelocityFrame) {
  // With b (along the relative velocity) != a (across it) the force is the rotated gradient: check
  // it against the field evaluated directly in a rotated world (obstacle moving along +y).
  CauchyFieldOptions o;
  const TrackedObstacle moving_y = Box(Vec3::Zero(), 0.3, Vec3(0, 0.5, 0));
  const TrackedObstacle moving_x = Box(Vec3::Zero(), 0.3, Vec3(0.5, 0, 0));
  // Rotating the whole layout by +90 degrees rotates the force by +90 degrees.
  const Vec3 p(0.7, 0.4, 0);
  const Vec3 p_rot(-0.4, 0.7, 0);
  const Vec3 f = CauchyForce(p, Vec3::Zero(), moving_x, o);
  const Vec3 f_rot = CauchyForce(p_rot, Vec3::Zero(), moving_y, o);
  EXPECT_NEAR(f_rot.x(), -f.y(), 1e-12);
  EXPECT_NEAR(f_rot.y(), f.x(), 1e-12);
}

TEST(CauchyField, ApproachWeightMatchesTheTimeToClosestApproach) {
  // Closed form against random configurations: w = 1 + tau / max(t_ca, t_min) when approaching,
  // t_ca = d.v_rel / |v_rel|^2 computed here from the geometry, 0 when receding.
  CauchyFieldOptions o;
  Rng rng(11);
  int approaching = 0, receding = 0;
  for (int k = 0; k < 500; ++k) {
    const Vec2 c(rng.uniform(-4, 4), rng.uniform(-4, 4));
    const Vec2 p(rng.uniform(-4, 4), rng.uniform(-4, 4));
    const Vec2 vo(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec2 vu(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec2 d = p - c, vr = vo - vu;
    if (vr.norm() <= o.still_speed_mps) continue;
    const TrackedObstacle box = Box(Vec3(c.x(), c.y(), 1.5), 0.3, Vec3(vo.x(), vo.y(), 0));
    const double w = ApproachWeight(Vec3(p.x(), p.y(), 1.0), Vec3(vu.x(), vu.y(), 0.3), box, o);
    // Time of closest approach by brute force over the relative motion d - vr t.
    double best_t = 0.0, best = d.norm();
    for (double t = 0.0; t <= 50.0; t += 1e-3)
      if ((d - vr * t).norm() < best) best = (d - vr * t).norm(), best_t = t;
    if (best_t <= 1e-3) {
      ++receding;
      EXPECT_EQ(w, 0.0) << k;
    } else if (best_t < 49.9) {
      ++approaching;
      EXPECT_NEAR(w, 1.0 + o.ttc_tau_s / std::max(best_t, o.ttc_min_s), 2e-2 * w) << k;
    }
  }
  EXPECT_GT(approaching, 50);
  EXPECT_GT(receding, 50);
  // No relative motion: weight 1 (a static obstacle next to a hovering vehicle still repels).
  EXPECT_EQ(ApproachWeight(Vec3::Zero(), Vec3::Zero(), Box(Vec3(1, 0, 0), 0.3), o), 1.0);
}

TEST(CauchyField, ImminentObstacleOutweighsANearerRecedingOne) {
  const Vec3 p(0, 0, 1.5);
  // Nearer obstacle at +x moving away (+x); farther one at -y approaching fast.
  const TrackedObstacles obs = {Box(Vec3(1.2, 0, 1.5), 0.3, Vec3(0.8, 0, 0)),
                                Box(Vec3(0, -2.0, 1.5), 0.3, Vec3(0, 1.0, 0))};
  const Vec3 dir = EscapeDirection(p, Vec3::Zero(), obs, Vec3(10, 0, 1.5));
  // Weighted: the receding obstacle is ignored, so the escape is straight away from the other (+y).
  EXPECT_NEAR(dir.y(), 1.0, 1e-9);
  CauchyFieldOptions reference;
  reference.approach_weighting = false;
  const Vec3 unweighted = EscapeDirection(p, Vec3::Zero(), obs, Vec3(10, 0, 1.5), reference);
  EXPECT_LT(unweighted.x(), -0.3);  // the reference field is pushed back by the receding one
}

}  // namespace
}  // namespace spot
