// Corridor trajectory optimisation: dense (1 ms) samples of each piece stay in its own polytope,
// speed stays under 1.05 vmax, boundary states are met, results are bit-for-bit repeatable.
#include <gtest/gtest.h>

#include "spot/core/rng.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/minco/traj_opt.hpp"

namespace spot {
namespace {

struct Problem {
  Corridor corridor;
  std::vector<Vec3> nodes;
  std::vector<double> durations;
};

// An L-shaped corridor of boxes, 1 m wide.
Problem LShape(double speed) {
  Problem p;
  p.corridor = {HPolytope::FromAabb(Aabb{Vec3(-0.5, -0.5, 1), Vec3(3.5, 0.5, 2)}),
                HPolytope::FromAabb(Aabb{Vec3(2.5, -0.5, 1), Vec3(3.5, 3.5, 2)}),
                HPolytope::FromAabb(Aabb{Vec3(2.5, 2.5, 1), Vec3(6.5, 3.5, 2)})};
  p.nodes = {Vec3(0, 0, 1.5), Vec3(3, 0, 1.5), Vec3(3, 3, 1.5), Vec3(6, 3, 1.5)};
  for (int i = 0; i < 3; ++i) p.durations.push_back((p.nodes[i + 1] - p.nodes[i]).norm() / speed);
  return p;
}

// Max over 1 ms samples of each piece's violation of its own polytope [m], and the max speed.
void DenseCheck(const PiecewisePolynomial& traj, const Corridor& corridor, double* max_violation, double* max_speed) {
  *max_violation = -1e9;
  *max_speed = 0.0;
  for (int i = 0; i < traj.num_pieces(); ++i) {
    const double t0 = traj.breaks()[i], t1 = traj.breaks()[i + 1];
    for (double t = t0; t <= t1; t += 1e-3) {
      const double tt = std::min(t, t1 - 1e-12);
      *max_violation = std::max(*max_violation, corridor[i].max_violation(traj.position(tt)));
      *max_speed = std::max(*max_speed, traj.velocity(tt).norm());
    }
  }
}

State AtRest(const Vec3& p, double t) {
  State s;
  s.p = p;
  s.t_s = t;
  return s;
}

std::vector<Vec3> Interior(const std::vector<Vec3>& nodes) { return {nodes.begin() + 1, nodes.end() - 1}; }

TEST(TrajOpt, JerkTrajectoryStaysInLShapedCorridorBelowSpeedLimit) {
  const Problem p = LShape(0.75);
  TrajOptOptions opt;
  const TrajOptResult r = OptimizeInCorridor(AtRest(p.nodes.front(), 10.0), AtRest(p.nodes.back(), 0.0), p.corridor,
                                             p.durations, Interior(p.nodes), opt);
  ASSERT_EQ(r.status, TrajOptStatus::kSuccess) << r.message;
  double viol = 0, speed = 0;
  DenseCheck(r.trajectory, p.corridor, &viol, &speed);
  EXPECT_LE(viol, 0.01);
  EXPECT_LE(speed, 1.05 * opt.max_speed_mps);
  EXPECT_NEAR(r.trajectory.t_begin(), 10.0, 1e-12);
  EXPECT_LT((r.trajectory.position(10.0) - p.nodes.front()).norm(), 1e-9);
  EXPECT_LT((r.trajectory.position(r.trajectory.t_end()) - p.nodes.back()).norm(), 1e-9);
  EXPECT_LT(r.trajectory.velocity(r.trajectory.t_end() - 1e-12).norm(), 1e-8);
  EXPECT_LT(r.trajectory.acceleration(10.0).norm(), 1e-8);
}

TEST(TrajOpt, SnapTrajectoryStaysInLShapedCorridorBelowSpeedLimit) {
  // Minimum snap with rest-to-rest ends peaks higher than minimum jerk: slower node timing.
  const Problem p = LShape(0.6);
  TrajOptOptions opt;
  opt.order = 4;
  opt.max_jerk_mps3 = 120.0;
  opt.smoothing = 1e-2;  // GCOPTER's smoothing width; 0.6 is SPOT's choice for its jerk problem
  const TrajOptResult r = OptimizeInCorridor(AtRest(p.nodes.front(), 0.0), AtRest(p.nodes.back(), 0.0), p.corridor,
                                             p.durations, Interior(p.nodes), opt);
  ASSERT_EQ(r.status, TrajOptStatus::kSuccess) << r.message;
  EXPECT_EQ(r.trajectory.degree(), 7);
  double viol = 0, speed = 0;
  DenseCheck(r.trajectory, p.corridor, &viol, &speed);
  EXPECT_LE(viol, 0.01);
  EXPECT_LE(speed, 1.05 * opt.max_speed_mps);
}

TEST(TrajOpt, TrajectoriesInRandomCiriCorridorsStayInsideAndUnderSpeedLimit) {
  Rng rng(31);
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Obstacles: random point spheres off a zig-zag path.
    std::vector<Vec3> nodes{Vec3(0, 0, 1.5)};
    for (int k = 0; k < 6; ++k) nodes.push_back(nodes.back() + Vec3{rng.uniform(0.6, 1.4), rng.uniform(-0.8, 0.8), rng.uniform(-0.3, 0.3)});
    std::vector<Vec3> pts;
    for (int s = 0; s < 25; ++s) {
      const Vec3 c{rng.uniform(-1, 9), rng.uniform(-3, 3), rng.uniform(0, 3)};
      for (int i = 0; i < 30; ++i) {
        Vec3 d{rng.normal(), rng.normal(), rng.normal()};
        pts.push_back(c + 0.3 * d.normalized());
      }
    }
    CorridorOptions copt;
    copt.robot_radius_m = 0.3;
    const CorridorResult cor = BuildCorridor(nodes, pts, copt);
    if (cor.status != CorridorStatus::kSuccess) continue;
    std::vector<double> durations;
    for (size_t i = 0; i + 1 < nodes.size(); ++i) durations.push_back((nodes[i + 1] - nodes[i]).norm() / 0.75);
    TrajOptOptions opt;
    const TrajOptResult r = OptimizeInCorridor(AtRest(nodes.front(), 0.0), AtRest(nodes.back(), 0.0), cor.polytopes,
                                               durations, Interior(nodes), opt);
    ASSERT_EQ(r.status, TrajOptStatus::kSuccess) << r.message;
    ++solved;
    double viol = 0, speed = 0;
    DenseCheck(r.trajectory, cor.polytopes, &viol, &speed);
    EXPECT_LE(viol, 0.01) << "trial " << trial;
    EXPECT_LE(speed, 1.05 * opt.max_speed_mps) << "trial " << trial;
  }
  EXPECT_GE(solved, 8);
}

// SPOT's solver settings (memory 8, stall stop): the same containment and speed properties in the
// same random corridors, in fewer evaluations than the full run, at a cost within 1 % of it.
TEST(TrajOpt, SpotSolverSettingsStayInsideAndMatchTheFullRunsCost) {
  Rng rng(31);
  int solved = 0, fewer = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Vec3> nodes{Vec3(0, 0, 1.5)};
    for (int k = 0; k < 6; ++k) nodes.push_back(nodes.back() + Vec3{rng.uniform(0.6, 1.4), rng.uniform(-0.8, 0.8), rng.uniform(-0.3, 0.3)});
    std::vector<Vec3> pts;
    for (int s = 0; s < 25; ++s) {
      const Vec3 c{rng.uniform(-1, 9), rng.uniform(-3, 3), rng.uniform(0, 3)};
      for (int i = 0; i < 30; ++i) {
        Vec3 d{rng.normal(), rng.normal(), rng.normal()};
        pts.push_back(c + 0.3 * d.normalized());
      }
    }
    CorridorOptions copt;
    copt.robot_radius_m = 0.3;
    const CorridorResult cor = BuildCorridor(nodes, pts, copt);
    if (cor.status != CorridorStatus::kSuccess) continue;
    std::vector<double> durations;
    for (size_t i = 0; i + 1 < nodes.size(); ++i) durations.push_back((nodes[i + 1] - nodes[i]).norm() / 0.75);
    const TrajOptOptions spot = SpotSolverSettings();
    ASSERT_EQ(spot.lbfgs_memory, 8);
    const TrajOptResult r = OptimizeInCorridor(AtRest(nodes.front(), 0.0), AtRest(nodes.back(), 0.0), cor.polytopes,
                                               durations, Interior(nodes), spot);
    const TrajOptResult full = OptimizeInCorridor(AtRest(nodes.front(), 0.0), AtRest(nodes.back(), 0.0),
                                                  cor.polytopes, durations, Interior(nodes), TrajOptOptions{});
    ASSERT_EQ(r.status, TrajOptStatus::kSuccess) << r.message;
    ASSERT_EQ(full.status, TrajOptStatus::kSuccess) << full.message;
    ++solved;
    double viol = 0, speed = 0;
    DenseCheck(r.trajectory, cor.polytopes, &viol, &speed);
    EXPECT_LE(viol, 0.01) << "trial " << trial;
    EXPECT_LE(speed, 1.05 * spot.max_speed_mps) << "trial " << trial;
    EXPECT_LE(r.cost, 1.01 * full.cost) << "trial " << trial;
    fewer += r.evaluations < full.evaluations ? 1 : 0;
  }
  EXPECT_GE(solved, 8);
  EXPECT_GE(fewer, solved / 2);
}

TEST(TrajOpt, RepeatedRunsAreBitIdentical) {
  const Problem p = LShape(0.9);
  auto run = [&] {
    return OptimizeInCorridor(AtRest(p.nodes.front(), 0.0), AtRest(p.nodes.back(), 0.0), p.corridor, p.durations,
                              Interior(p.nodes));
  };
  const TrajOptResult a = run(), b = run();
  ASSERT_EQ(a.status, TrajOptStatus::kSuccess);
  ASSERT_EQ(a.trajectory.num_pieces(), b.trajectory.num_pieces());
  for (int i = 0; i < a.trajectory.num_pieces(); ++i)
    EXPECT_EQ(a.trajectory.coeffs()[i], b.trajectory.coeffs()[i]);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(TrajOpt, DisjointPolytopesAndBadSizesAreReported) {
  Problem p = LShape(0.75);
  std::vector<double> short_durations{1.0};
  EXPECT_EQ(OptimizeInCorridor(State{}, State{}, p.corridor, short_durations, Interior(p.nodes)).status,
            TrajOptStatus::kInvalidInput);
  p.corridor[1] = HPolytope::FromAabb(Aabb{Vec3(10, 10, 10), Vec3(11, 11, 11)});
  const TrajOptResult r = OptimizeInCorridor(AtRest(p.nodes.front(), 0.0), AtRest(p.nodes.back(), 0.0), p.corridor,
                                             p.durations, Interior(p.nodes));
  EXPECT_EQ(r.status, TrajOptStatus::kNoVertices);
  EXPECT_STREQ(to_string(r.status), "no_vertices");
}

}  // namespace
}  // namespace spot
