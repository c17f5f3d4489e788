// SUPER's exploratory trajectory optimiser (its exp_traj_optimizer_s4.cpp, configured by
// click_smooth_ros1.yaml `traj_opt/exp_traj`; docs/baselines.md "SUPER's exploratory trajectory"):
// one optimisation of the durations and the waypoints of a minimum-snap trajectory through a
// corridor, from the start state to rest at the goal.
//
// Variables: one tau per piece (GCOPTER's tau -> T map, sampled_penalties.hpp) and the interior
// waypoints, free (`pos_constraint_type` 1). Cost:
//   int |snap|^2 + rho sum T + the sampled penalties on 15 + 1 nodes per piece
//   (sampled_penalties.hpp: piece i's faces, the waypoint attractors, speed, acceleration, body
//   rate, thrust as a force; no jerk penalty: penna_jerk < 0).
// Waypoint i (between pieces i and i + 1) is drawn to the Chebyshev centre of the two polytopes'
// intersection, within half its radius (SUPER's findInteriorDist / 2: the attractor and its dead
// distance). The start: waypoints at the attractors, durations from the guide's time stamps at the
// guide points nearest the attractors (each at least 0.01 s), times 0.8 (processCorridorWithGuideTraj
// and setupProblemAndCheck). The result must pass SUPER's node test (face 0.2 m, acceleration, body
// rate, thrust; its speed test is commented out there) and a run whose line search failed is no
// result (lbfgs_optimize's negative return).
#pragma once

#include <string>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/state.hpp"
#include "spot/minco/traj_opt.hpp"
#include "spot/super/sampled_penalties.hpp"

namespace spot::super {

// One exploratory problem: from `start` (p, v, a, j at start.t_s) to rest at `goal` through
// `corridor` (one polytope per piece, consecutive ones overlapping), started from the guide: a
// path from the start towards the goal with time stamps from 0 (SUPER's guide_path, guide_t).
struct ExploratoryProblem {
  State start;
  Vec3 goal = Vec3::Zero();
  Corridor corridor;
  std::vector<Vec3> guide_path;
  std::vector<double> guide_stamps_s;
};

// SUPER's exploratory penalties (click_smooth_ros1.yaml `exp_traj` and `boundary`): corridor 5e6,
// attractors 1e3, speed and acceleration 5e5 on 5 m/s and 5 m/s^2, body rate 5e5 and thrust 1e5 on
// the attitude limits, the thrust in newtons of SUPER's 1.64 kg (flatness/mass), smoothing 0.01,
// 15 nodes per piece.
SampledPenaltyOptions SupersExploratoryPenalties();

// SUPER's L-BFGS run (lbfgs_params of ExpTrajOpt::optimize): the line search of SUPER's lbfgs.hpp
// (Lewis-Overton weak Wolfe by bracketing: LBFGS++'s LineSearchBracketing,
// TrajOptOptions::lbfgs_bracketing; liblbfgs' backtracking search gave up on these penalties),
// memory 256, past 3, delta 5e-6 (opt_accuracy); SUPER's run has no cap, ours stops at 3 000
// evaluations (the result then goes to the node test).
TrajOptOptions ExploratorySolverSettings();

struct ExploratoryOptions {
  double weight_time = 12000.0;  // penna_t (rho)
  double weight_energy = 1.0;    // block_energy_cost false: the snap energy counts
  SampledPenaltyOptions penalties = SupersExploratoryPenalties();
  double initial_time_scale = 0.8;  // setupProblemAndCheck: times *= 0.8
  double min_initial_piece_s = 0.01;
  TrajOptOptions solver = ExploratorySolverSettings();
};

struct ExploratoryResult {
  // False when the problem was degenerate, the line search failed or the node test refused the
  // result; the trajectory is then empty and `message` says why.
  bool ok = false;
  PiecewisePolynomial trajectory;
  double cost = 0.0;
  int evaluations = 0;
  // The result's node peaks (all faces evaluated).
  PenaltyPeaks peaks;
  std::string message;
};

// SUPER's SimplifySFC (data_structure/base/polytope.h), run on the corridor before its exploratory
// optimisation: with more than two polytopes, keep those from the last one holding `start` to the
// first one holding `goal` (within 0.01 m: PointIsInside's margin; the first of them when that
// comes earlier), then greedily drop every polytope whose predecessor already overlaps (with
// interior) a later one, up to the first that holds the goal. False when no polytope holds the
// start or the goal (SUPER: "Ill corridor"); the corridor is then unchanged.
bool SimplifyCorridor(const Vec3& start, const Vec3& goal, Corridor* corridor);

// The problem's attractors (Chebyshev centres of consecutive polytopes' intersections, half their
// radius); false when an intersection has no interior (SUPER: "Failed findInteriorDist").
bool ExploratoryAttractors(const Corridor& corridor, Attractors* out);
// True when `problem` can be optimised: a corridor of at least one polytope with faces, a guide of
// at least two points with as many stamps, finite states.
bool ExploratoryWellPosed(const ExploratoryProblem& problem);
// SUPER's starting point [tau_1 .. tau_N, q_1 .. q_{N-1}]; empty when not well posed or an
// intersection is empty.
std::vector<double> ExploratoryInitialPoint(const ExploratoryProblem& problem, const ExploratoryOptions& options);
// The cost at x and its gradient (grad may be null); NaN when not well posed.
double ExploratoryCost(const ExploratoryProblem& problem, const ExploratoryOptions& options,
                       const std::vector<double>& x, std::vector<double>* grad);
// Minimise from SUPER's starting point, then SUPER's acceptance.
ExploratoryResult OptimizeExploratory(const ExploratoryProblem& problem, const ExploratoryOptions& options);

}  // namespace spot::super
