// The one safety criterion against a brute-force closest-approach oracle on random scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "spot/collision/safety_criterion.hpp"
#include "spot/core/rng.hpp"

namespace spot {
namespace {

// Exact predicted distance from q to the constant-velocity points at time t (observed at t = 0).
double Exact(const std::vector<Vec3>& pts, const std::vector<Vec3>& vel, const Vec3& q, double t) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i) d = std::min(d, (pts[i] + t * vel[i] - q).norm());
  return d;
}

TEST(SafetyCriterion, AgreesWithBruteForceClosestApproachOnRandomScenes) {
  Rng rng(23);
  const SafetyCriterion crit;
  const StHashGridOptions grid;  // 0.1 s bins: a query reads the points at the nearest bin time
  const double v_obs = 0.5, v_traj = 1.2;
  // Error of a scan against the exact closest approach over its window: the bin's time offset
  // (v_obs dt_bin / 2) and the gap between samples (relative speed x sample_dt / 2).
  const double bin_err = v_obs * grid.time_bin_s / 2.0;
  const double gap_err = (v_obs + v_traj) * crit.sample_dt_s / 2.0;
  int conflicts = 0, safe = 0;
  for (int scene = 0; scene < 300; ++scene) {
    std::vector<Vec3> pts, vel;
    for (int i = 0; i < 8; ++i) {
      pts.emplace_back(rng.uniform(-1, 7), rng.uniform(-3, 3), rng.uniform(1.0, 2.0));
      const double a = rng.uniform(0, 6.283185307179586), s = rng.uniform(0, v_obs);
      vel.emplace_back(s * std::cos(a), s * std::sin(a), 0.0);
    }
    const ClearanceMap map({}, pts, vel, 0.0, Vec3(0, 0, 1.5));
    State a, b;
    a.p = Vec3(0, 0, 1.5);
    b.p = Vec3(rng.uniform(2, 5), rng.uniform(-1, 1), 1.5);
    b.t_s = (b.p - a.p).norm() / 0.8;  // a quintic rest-to-rest: peak speed 1.875 x 0.8 < 1.2 x 1.25
    const PiecewisePolynomial traj = PiecewisePolynomial::QuinticBetween(a, b);
    const double t0 = rng.uniform(0.0, 1.0);
    const ConflictScan scan = ScanConflicts(traj, t0, map, crit);
    // The window is the contract's (within the grid's horizon).
    EXPECT_NEAR(scan.t_window_end_s,
                std::min(grid.horizon_s, std::max(t0 + std::max(3.0, 0.5 * b.t_s), b.t_s + 3.0)), 1e-12);
    // Brute force over the window at 1 ms, up to the scan's first conflict.
    const double t_stop = scan.safe() ? scan.t_window_end_s : scan.t_conflict_s;
    double brute = std::numeric_limits<double>::infinity();
    for (double t = t0; t <= t_stop - crit.sample_dt_s + 1e-9; t += 1e-3)
      brute = std::min(brute, Exact(pts, vel, traj.position(t), t));
    // No conflict before the first one reported (nor in the whole window when safe)...
    EXPECT_GE(brute, crit.min_distance_m - bin_err - gap_err) << scene;
    if (scan.safe()) {
      ++safe;
      // ...and at every sample time the exact distance is clear up to the bin's offset.
      for (double t = t0; t <= scan.t_window_end_s; t += crit.sample_dt_s)
        EXPECT_GE(Exact(pts, vel, traj.position(t), t), crit.min_distance_m - bin_err) << scene;
    } else {
      ++conflicts;
      // The reported conflict is one, up to the bin's offset.
      EXPECT_LT(Exact(pts, vel, traj.position(scan.t_conflict_s), scan.t_conflict_s),
                crit.min_distance_m + bin_err)
          << scene;
    }
    // Holding at a point: the same oracle.
    const Vec3 q(rng.uniform(0, 5), rng.uniform(-2, 2), 1.5);
    const ConflictScan hold = ScanHold(q, t0, map, crit);
    EXPECT_NEAR(hold.t_window_end_s, t0 + 3.0, 1e-12);
    double hold_min = std::numeric_limits<double>::infinity();
    for (double t = t0; t <= hold.t_window_end_s; t += 1e-3) hold_min = std::min(hold_min, Exact(pts, vel, q, t));
    if (hold.safe()) {
      EXPECT_GE(hold_min, crit.min_distance_m - bin_err - v_obs * crit.sample_dt_s / 2.0) << scene;
    } else {
      EXPECT_LT(hold_min, crit.min_distance_m + bin_err) << scene;
    }
  }
  // Both verdicts occur often enough for the comparison to mean something.
  EXPECT_GT(conflicts, 30);
  EXPECT_GT(safe, 30);
}

TEST(SafetyCriterion, WindowStopsAtThePredictionHorizon) {
  // A long trajectory (T = 20 s: window 10 s) against a grid of 8 s: the scan ends at 8 s, and a
  // point that would reach the trajectory only at 9 s is not reported from a frozen last bin.
  State a, b;
  a.p = Vec3(0, 0, 1.5);
  b.p = Vec3(20, 0, 1.5);
  b.t_s = 20.0;
  const PiecewisePolynomial traj = PiecewisePolynomial::QuinticBetween(a, b);
  const Vec3 at9 = traj.position(9.0);
  // Parked 0.3 m beside where the vehicle is at 9 s, from t = 0 on (static in time).
  const ClearanceMap map({}, {at9 + Vec3(0, 0.3, 0)}, {Vec3(0, 1e-3, 0)}, 0.0, Vec3(0, 0, 1.5));
  const ConflictScan s = ScanConflicts(traj, 0.0, map);
  EXPECT_DOUBLE_EQ(s.t_window_end_s, 8.0);
  EXPECT_TRUE(s.safe());
  EXPECT_GT(s.min_distance_m, 0.5);
}

}  // namespace
}  // namespace spot
