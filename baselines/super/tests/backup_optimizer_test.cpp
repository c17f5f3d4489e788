// SUPER's backup optimiser: its gradient against central differences of its cost, its cost against
// the closed form where no penalty is active, and its optimum against the invariants of a backup
// (leaves the exploratory trajectory C3 at ts in [t0, te], ends at rest inside the polytope, within
// the caps and SUPER's attitude limits). The flatness chain rule against differences of DemandAt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "central_difference.hpp"
#include "spot/core/dynamic_limits.hpp"
#include "spot/core/rng.hpp"
#include "spot/super/attitude_limits.hpp"
#include "spot/super/backup_optimizer.hpp"

namespace spot::super {
namespace {

// One septic piece over [0, 6] s: p0 + v t plus small random higher terms (a curved flight).
PiecewisePolynomial Exploratory(Rng& rng, const Vec3& p0, const Vec3& v, double wobble) {
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 8);
  c.col(0) = p0;
  c.col(1) = v;
  for (int k = 2; k < 8; ++k)
    for (int d = 0; d < 3; ++d) c(d, k) = wobble * rng.uniform(-1, 1) / std::pow(3.0, k);
  return PiecewisePolynomial({0.0, 6.0}, {c});
}

// SUPER's problem and starting point (5 m/s^2) in the box.
JointBackupProblem Problem(const PiecewisePolynomial& exp, const Aabb& box, double t0, double te) {
  return SupersBackupProblem(exp, t0, te, HPolytope::FromAabb(box), 5.0);
}

TEST(SuperJointBackup, CostGradientMatchesCentralDifferences) {
  Rng rng(41);
  JointBackupOptions o;
  // Penalties of unit scale and a wide smoothing, so that differences resolve the kinks' blends.
  o.penalties.weight_corridor = o.penalties.weight_speed = o.penalties.weight_accel = o.penalties.weight_body_rate =
      o.penalties.weight_thrust = 10.0;
  o.weight_branch = 3.0;
  o.weight_time = 2.0;
  o.penalties.smoothing = 0.5;
  int active = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const PiecewisePolynomial exp = Exploratory(rng, Vec3(0, 0, 1.5), Vec3(3.0, 0.5, 0.1), 2.0);
    const JointBackupProblem pr = Problem(exp, Aabb{Vec3(-1, -1, 0.5), Vec3(3.5, 1.5, 2.5)}, 0.1, 1.0);
    std::vector<double> x = JointBackupInitialPoint(pr, o);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] += rng.uniform(-0.3, 0.3);
    std::vector<double> g;
    const double f = JointBackupCost(pr, o, x, &g);
    ASSERT_TRUE(std::isfinite(f));
    // Some penalty must be active, or the test would check the two linear terms only.
    if (f > o.weight_time * 5.0 + o.weight_branch * 1.0) ++active;
    const auto cost = [&](const std::vector<double>& at) { return JointBackupCost(pr, o, at, nullptr); };
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double fd = CentralDifference(cost, x, i);
      EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "trial " << trial << " variable " << i;
    }
  }
  EXPECT_GE(active, 6);
}

TEST(SuperJointBackup, WithoutActivePenaltiesTheCostIsTheTimeAndBranchTerms) {
  // A slow, straight flight in a large box: no face, speed, acceleration, body-rate or thrust term
  // is active at SUPER's starting point with a long duration, so the cost is rho T + w_ts (te - ts).
  Rng rng(5);
  const PiecewisePolynomial exp = Exploratory(rng, Vec3(0, 0, 1.5), Vec3(0.5, 0, 0), 0.0);
  JointBackupProblem pr = Problem(exp, Aabb{Vec3(-10, -10, -10), Vec3(10, 10, 10)}, 0.0, 2.0);
  pr.initial_branch_s = 1.2;
  pr.initial_duration_s = 3.0;
  const JointBackupOptions o;
  const std::vector<double> x = JointBackupInitialPoint(pr, o);
  const double f = JointBackupCost(pr, o, x, nullptr);
  EXPECT_NEAR(f, o.weight_time * 3.0 + o.weight_branch * (2.0 - 1.2), 1e-6 * f);
}

TEST(SuperJointBackup, TheOptimumBranchesLateAndComesToRestInsideWithinTheLimits) {
  // Flying at 3 m/s along x toward the polytope's far face at x = 4: a stop needs at least
  // v^2 / (2 a) = 0.9 m at 5 m/s^2, so the branch can lie no later than x = 3.1.
  Rng rng(7);
  const PiecewisePolynomial exp = Exploratory(rng, Vec3(0, 0, 1.5), Vec3(3.0, 0.0, 0.0), 0.0);
  const Aabb box{Vec3(-1, -1, 0.5), Vec3(4, 1, 2.5)};
  const double te = 3.9 / 3.0;
  const JointBackupProblem pr = Problem(exp, box, 0.0, te);
  const JointBackupOptions o;
  const JointBackupResult r = OptimizeJointBackup(pr, o);
  ASSERT_TRUE(r.ok) << r.message;
  const PiecewisePolynomial& b = r.trajectory;
  EXPECT_GE(r.branch_s, 0.0);
  EXPECT_LE(r.branch_s, te);
  EXPECT_NEAR(b.t_begin(), r.branch_s, 1e-12);
  EXPECT_NEAR(b.t_end(), r.branch_s + r.duration_s, 1e-9);
  for (int d = 0; d <= 3; ++d)
    EXPECT_LT((b.evaluate(r.branch_s, d) - exp.evaluate(r.branch_s, d)).norm(), 1e-6) << "derivative " << d;
  for (int d = 1; d <= 3; ++d) EXPECT_LT(b.evaluate(b.t_end() - 1e-9, d).norm(), 1e-4) << "derivative " << d;
  const HPolytope poly = HPolytope::FromAabb(box);
  double peak_v = 0.0, peak_a = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double t = b.t_begin() + b.duration() * k / 400.0;
    EXPECT_LE(poly.max_violation(b.position(t)), 0.02) << k;
    peak_v = std::max(peak_v, b.velocity(t).norm());
    peak_a = std::max(peak_a, b.acceleration(t).norm());
  }
  EXPECT_LE(peak_v, kHandOverTolerance * o.penalties.max_speed_mps);
  EXPECT_LE(peak_a, kHandOverTolerance * o.penalties.max_accel_mps2);
  EXPECT_TRUE(WithinAttitudeLimits(SampleAttitude(b, *o.penalties.attitude, 12), *o.penalties.attitude));
  // Late: after the heuristic's half-way point, and no later than a stop allows.
  const double xb = exp.position(r.branch_s).x();
  EXPECT_GT(xb, 1.5);
  EXPECT_LT(xb, 3.1);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_LE(r.evaluations, o.solver.max_evaluations);
}

TEST(SuperJointBackup, DegenerateProblemsAreRefusedEverywhere) {
  Rng rng(3);
  const PiecewisePolynomial exp = Exploratory(rng, Vec3(0, 0, 1.5), Vec3(1, 0, 0), 0.0);
  const JointBackupOptions o;
  const JointBackupProblem good = Problem(exp, Aabb{Vec3(-1, -1, 0.5), Vec3(4, 1, 2.5)}, 0.0, 1.0);
  ASSERT_TRUE(JointBackupWellPosed(good, o));
  const std::vector<double> x = JointBackupInitialPoint(good, o);
  // An empty window (te = t0), and a polytope whose every row is degenerate (no face survives
  // normalisation: it would bound nothing).
  const JointBackupProblem empty_window = Problem(exp, Aabb{Vec3(-1, -1, 0.5), Vec3(4, 1, 2.5)}, 1.0, 1.0);
  JointBackupProblem no_faces_mut = good;
  no_faces_mut.polytope.A = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(3, 3);
  no_faces_mut.polytope.b = Eigen::VectorXd::Ones(3);
  const JointBackupProblem& no_faces = no_faces_mut;
  for (const JointBackupProblem* bad : {&empty_window, &no_faces}) {
    EXPECT_FALSE(JointBackupWellPosed(*bad, o));
    EXPECT_FALSE(OptimizeJointBackup(*bad, o).ok);
    EXPECT_TRUE(JointBackupInitialPoint(*bad, o).empty());
    std::vector<double> g;
    EXPECT_TRUE(std::isnan(JointBackupCost(*bad, o, x, &g)));
  }
}

TEST(AttitudeLimits, DemandBackwardIsTheChainRuleOfDemandAt) {
  Rng rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 a(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-6, 6));
    const Vec3 j(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-40, 40));
    const Vec3 gw(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double gt = rng.uniform(-1, 1);
    // K = gw . w + gt * thrust: its gradient is DemandBackward's.
    auto k = [&](const Vec3& aa, const Vec3& jj) {
      const AttitudeDemand d = DemandAt(aa, jj);
      return gw.dot(d.body_rate_radps) + gt * d.thrust_mps2;
    };
    Vec3 ga = Vec3::Zero(), gj = Vec3::Zero();
    DemandBackward(a, j, gw, gt, &ga, &gj);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vec3 ap = a, am = a, jp = j, jm = j;
      ap[i] += h;
      am[i] -= h;
      jp[i] += h;
      jm[i] -= h;
      EXPECT_NEAR(ga[i], (k(ap, j) - k(am, j)) / (2 * h), 1e-5) << "trial " << trial << " a " << i;
      EXPECT_NEAR(gj[i], (k(a, jp) - k(a, jm)) / (2 * h), 1e-5) << "trial " << trial << " j " << i;
    }
  }
}

}  // namespace
}  // namespace spot::super
