// Corridor trajectory optimisation: dense (1 ms) samples of each piece stay in its own polytope,
// speed stays under 1.05 vmax, boundary states are met, results are bit-for-bit repeatable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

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

// A zig-zag path of `legs` steps from (0, 0, 1.5) and `spheres` random spheres of 30 points each
// (radius 0.3, centres x in [-1, x_hi]) off it, drawn from rng in this order.
struct CorridorScene {
  std::vector<Vec3> nodes;
  std::vector<Vec3> pts;
};
CorridorScene RandomCorridorScene(Rng& rng, int legs, int spheres, double x_hi) {
  CorridorScene scene;
  scene.nodes.push_back(Vec3(0, 0, 1.5));
  for (int k = 0; k < legs; ++k)
    scene.nodes.push_back(scene.nodes.back() +
                          Vec3{rng.uniform(0.6, 1.4), rng.uniform(-0.8, 0.8), rng.uniform(-0.3, 0.3)});
  for (int s = 0; s < spheres; ++s) {
    const Vec3 c{rng.uniform(-1, x_hi), rng.uniform(-3, 3), rng.uniform(0, 3)};
    for (int i = 0; i < 30; ++i) {
      Vec3 d{rng.normal(), rng.normal(), rng.normal()};
      scene.pts.push_back(c + 0.3 * d.normalized());
    }
  }
  return scene;
}

TEST(TrajOpt, TrajectoriesInRandomCiriCorridorsStayInsideAndUnderSpeedLimit) {
  Rng rng(31);
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Obstacles: random point spheres off a zig-zag path.
    const CorridorScene scene = RandomCorridorScene(rng, 6, 25, 9.0);
    const std::vector<Vec3>& nodes = scene.nodes;
    const std::vector<Vec3>& pts = scene.pts;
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
    const CorridorScene scene = RandomCorridorScene(rng, 6, 25, 9.0);
    const std::vector<Vec3>& nodes = scene.nodes;
    const std::vector<Vec3>& pts = scene.pts;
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

// The bits of the optimised trajectories (coefficients, cost, evaluations, corridor violation and
// top speed) for both orders in random CIRI corridors, with durations short enough that the speed,
// acceleration (and for s = 4 jerk) penalties are active: FNV-1a recorded with the code of main
// 14c4b32 (before the penalties' single-column gradient product), re-recorded on 2026-12-23 when
// the corridors' MVIE took the exact LP's interior point (the corridors moved, not this code).
// Every planner runs this optimiser, so a change of rounding here would move every trial.
TEST(TrajOpt, RandomCorridorResultsMatchTheRecordedHash) {
  Rng rng(77);
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    for (int k = 0; k < 8; ++k) h = (h ^ ((b >> (8 * k)) & 0xffu)) * 1099511628211ull;
  };
  int solved = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const CorridorScene scene = RandomCorridorScene(rng, 5, 20, 8.0);
    const std::vector<Vec3>& nodes = scene.nodes;
    const std::vector<Vec3>& pts = scene.pts;
    CorridorOptions copt;
    copt.robot_radius_m = 0.3;
    const CorridorResult cor = BuildCorridor(nodes, pts, copt);
    if (cor.status != CorridorStatus::kSuccess) continue;
    const int order = 3 + trial % 2;
    TrajOptOptions opt;
    opt.order = order;
    if (order == 4) {
      opt.max_jerk_mps3 = 120.0;
      opt.smoothing = 1e-2;
    }
    const double speed = trial % 3 == 0 ? 0.75 : 1.6 * opt.max_speed_mps;
    std::vector<double> durations;
    for (size_t i = 0; i + 1 < nodes.size(); ++i) durations.push_back((nodes[i + 1] - nodes[i]).norm() / speed);
    const TrajOptResult r = OptimizeInCorridor(AtRest(nodes.front(), 0.0), AtRest(nodes.back(), 0.0), cor.polytopes,
                                               durations, Interior(nodes), opt);
    mix(static_cast<double>(r.status));
    if (r.status != TrajOptStatus::kSuccess) continue;
    ++solved;
    mix(r.cost);
    mix(static_cast<double>(r.evaluations));
    mix(r.max_corridor_violation_m);
    mix(r.max_speed_mps);
    for (const auto& c : r.trajectory.coeffs())
      for (int i = 0; i < c.size(); ++i) mix(c(i));
  }
  EXPECT_GE(solved, 8);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  EXPECT_STREQ(text, "6d6c5b5f653c4e4f");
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

constexpr LbfgsBackend kAllBackends[] = {LbfgsBackend::kNlopt, LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp};

// Closed form: with a corridor far larger than the motion and caps far above it, only the jerk
// energy is left and the interior waypoints are free, so the optimum over them is the single
// rest-to-rest minimum-jerk quintic p0 + d (10 s^3 - 15 s^4 + 6 s^5), s = t / T, whose energy is
// 720 |d|^2 / T^5 and which passes the breaks at its own positions (MINCO reproduces it exactly).
// Every backend must reach it.
TEST(TrajOptBackends, EveryBackendReachesTheMinimumJerkQuinticWhenNothingIsActive) {
  const Vec3 p0(0, 0, 1.5), d(4.0, 1.0, 0.5);
  const std::vector<double> durations{1.0, 1.5, 0.7, 1.3};
  double total = 0.0;
  for (double t : durations) total += t;
  const Corridor corridor(durations.size(), HPolytope::FromAabb(Aabb{Vec3(-20, -20, -20), Vec3(20, 20, 20)}));
  // Seeds off the quintic: evenly spaced on the straight line plus a sideways bump.
  std::vector<Vec3> seeds;
  for (std::size_t i = 1; i < durations.size(); ++i)
    seeds.push_back(p0 + d * (static_cast<double>(i) / durations.size()) + Vec3(0, 0.8, -0.3));
  const double exact = 720.0 * d.squaredNorm() / std::pow(total, 5);
  for (LbfgsBackend b : kAllBackends) {
    TrajOptOptions opt;
    opt.max_speed_mps = 100.0;
    opt.max_accel_mps2 = 100.0;
    opt.relative_tolerance = 1e-12;
    opt.max_evaluations = 3000;
    opt.backend = b;
    const TrajOptResult r = OptimizeInCorridor(AtRest(p0, 0.0), AtRest(p0 + d, 0.0), corridor, durations, seeds, opt);
    ASSERT_EQ(r.status, TrajOptStatus::kSuccess) << to_string(b) << ": " << r.message;
    EXPECT_NEAR(r.cost, exact, 1e-6 * exact) << to_string(b);
    double t = 0.0;
    for (std::size_t i = 0; i + 1 < durations.size(); ++i) {
      t += durations[i];
      const double s = t / total;
      const Vec3 quintic = p0 + d * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
      EXPECT_LT((r.trajectory.position(t) - quintic).norm(), 2e-3) << to_string(b) << " waypoint " << i;
    }
  }
}

// Every backend keeps the corridor and the speed cap in the L-shaped corridor (as NLopt does), lands
// within 2 % of NLopt's cost, and gives bit-identical results when run twice.
TEST(TrajOptBackends, EveryBackendStaysInsideMatchesNloptAndRepeatsBitForBit) {
  for (int order : {3, 4}) {
    const Problem p = LShape(order == 3 ? 0.75 : 0.6);
    TrajOptOptions opt;
    opt.order = order;
    if (order == 4) {
      opt.max_jerk_mps3 = 120.0;
      opt.smoothing = 1e-2;
    }
    auto run = [&](LbfgsBackend b) {
      TrajOptOptions o = opt;
      o.backend = b;
      return OptimizeInCorridor(AtRest(p.nodes.front(), 0.0), AtRest(p.nodes.back(), 0.0), p.corridor, p.durations,
                                Interior(p.nodes), o);
    };
    const TrajOptResult nlopt = run(LbfgsBackend::kNlopt);
    ASSERT_EQ(nlopt.status, TrajOptStatus::kSuccess);
    for (LbfgsBackend b : kAllBackends) {
      const TrajOptResult a = run(b), again = run(b);
      ASSERT_EQ(a.status, TrajOptStatus::kSuccess) << to_string(b) << ": " << a.message;
      double viol = 0, speed = 0;
      DenseCheck(a.trajectory, p.corridor, &viol, &speed);
      EXPECT_LE(viol, 0.01) << to_string(b) << " order " << order;
      EXPECT_LE(speed, 1.05 * opt.max_speed_mps) << to_string(b) << " order " << order;
      EXPECT_LE(a.cost, 1.02 * nlopt.cost) << to_string(b) << " order " << order;
      EXPECT_GE(a.cost, 0.98 * nlopt.cost) << to_string(b) << " order " << order;
      EXPECT_EQ(a.evaluations, again.evaluations) << to_string(b);
      EXPECT_EQ(a.cost, again.cost) << to_string(b);
      ASSERT_EQ(a.trajectory.num_pieces(), again.trajectory.num_pieces());
      for (int i = 0; i < a.trajectory.num_pieces(); ++i)
        EXPECT_EQ(a.trajectory.coeffs()[i], again.trajectory.coeffs()[i]) << to_string(b);
    }
  }
}

// The evaluation cap is a hard count for every backend: a run (plus the initial and the final
// evaluation, and at most one restart) never evaluates more, and a binding cap is used up.
TEST(TrajOptBackends, EvaluationCapIsAHardCountForEveryBackend) {
  const Problem p = LShape(0.75);
  for (LbfgsBackend b : kAllBackends) {
    for (int cap : {1, 7, 25}) {
      TrajOptOptions opt;
      opt.max_evaluations = cap;
      opt.relative_tolerance = 1e-15;  // so the cap, not convergence, ends the run
      opt.backend = b;
      const TrajOptResult r = OptimizeInCorridor(AtRest(p.nodes.front(), 0.0), AtRest(p.nodes.back(), 0.0),
                                                 p.corridor, p.durations, Interior(p.nodes), opt);
      EXPECT_LE(r.evaluations, 2 * cap + 2) << to_string(b) << " cap " << cap;
      EXPECT_GE(r.evaluations, cap + 2) << to_string(b) << " cap " << cap;
    }
  }
}

// The observer sees each call's exact input once, and replaying what it saw repeats the result.
TEST(TrajOptBackends, ObserverSeesTheInputAndItsReplayRepeatsTheResult) {
  const Problem p = LShape(0.75);
  std::vector<TrajOptProblem> seen;
  std::vector<double> seen_costs;
  TrajOptOptions opt;
  opt.observer = [&](const TrajOptProblem& prob, const TrajOptResult& res) {
    seen.push_back(prob);
    seen_costs.push_back(res.cost);
  };
  const TrajOptResult r = OptimizeInCorridor(AtRest(p.nodes.front(), 2.0), AtRest(p.nodes.back(), 0.0), p.corridor,
                                             p.durations, Interior(p.nodes), opt);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen_costs[0], r.cost);
  EXPECT_FALSE(seen[0].options.observer);
  EXPECT_EQ(seen[0].start.t_s, 2.0);
  EXPECT_EQ(seen[0].durations_s, p.durations);
  ASSERT_EQ(seen[0].corridor.size(), p.corridor.size());
  EXPECT_EQ(seen[0].corridor[1].b, p.corridor[1].b);
  const TrajOptResult replay = OptimizeInCorridor(seen[0]);
  EXPECT_EQ(replay.cost, r.cost);
  EXPECT_EQ(replay.evaluations, r.evaluations);
  EXPECT_EQ(seen.size(), 1u);  // the replayed options carry no observer
}

TEST(TrajOptBackends, BackendNames) {
  EXPECT_STREQ(to_string(LbfgsBackend::kNlopt), "nlopt");
  EXPECT_STREQ(to_string(LbfgsBackend::kLiblbfgs), "liblbfgs");
  EXPECT_STREQ(to_string(LbfgsBackend::kLbfgspp), "lbfgspp");
}

}  // namespace
}  // namespace spot
