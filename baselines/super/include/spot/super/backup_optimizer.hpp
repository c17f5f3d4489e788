// SUPER's backup optimiser (its backup_traj_optimizer_s4.cpp, configured by click_smooth_ros1.yaml
// `traj_opt/backup_traj`; docs/baselines.md "SUPER's backup"): one optimisation that chooses, at
// once, where the backup leaves the exploratory trajectory and how it comes to rest.
//
// Variables (8 for SUPER's two pieces): the total duration T (GCOPTER's tau -> T map, both pieces
// T / 2: `uniform_time_en`), the interior waypoint and the rest point (free positions:
// `pos_constraint_type` 1), and the branch time ts in [t0, te] (ts = mid + half sin(sigma)).
// The head state is the exploratory trajectory's (p, v, a, j) at ts, the tail (rest point, 0, 0, 0).
// Cost (no control effort: `block_energy_cost`):
//   rho T + w_ts (te - ts) + the sampled penalties on 12 + 1 nodes per piece (sampled_penalties.hpp:
//   faces, speed, acceleration, body rate, thrust as a force), w and thrust from flatness
//   (attitude_limits.hpp, which leaves out the rotor drag of SUPER's flatness map). The result
//   must pass SUPER's node test (SupersNodeTestFailure: speed, acceleration, body rate, thrust;
//   its face test never fires there) and a run whose line search failed is no result, as in
//   SUPER (lbfgs_optimize's negative return). The head state's gradient reaches ts
// through the exploratory trajectory's next derivative (MINCO's boundary gradient, minco.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/minco/traj_opt.hpp"
#include "spot/super/attitude_limits.hpp"
#include "spot/super/sampled_penalties.hpp"

namespace spot::super {

// One backup problem: branch off `exploratory` at ts in [t0_s, te_s] and come to rest inside
// `polytope`, starting from SUPER's heuristic (ts, duration, rest point).
struct JointBackupProblem {
  PiecewisePolynomial exploratory;
  double t0_s = 0.0;
  double te_s = 0.0;
  double initial_branch_s = 0.0;
  double initial_duration_s = 0.0;
  Vec3 initial_rest = Vec3::Zero();
  HPolytope polytope;
};

// The problem of SUPER's backup on `exploratory` over [t0, te] in `polytope`, starting from SUPER's
// heuristic: branch time max((t0 + te) / 2, te - |v(te)| / amax), duration te - that, rest point
// p(te) (generateBackupTrajectory's heu_ts, heu_dur, heu_p).
JointBackupProblem SupersBackupProblem(const PiecewisePolynomial& exploratory, double t0_s, double te_s,
                                       const HPolytope& polytope, double max_accel_mps2);

// SUPER's L-BFGS run of the backup (backup_traj_optimizer_s4.cpp's lbfgs_params): the line search
// of SUPER's lbfgs.hpp (Lewis-Overton weak Wolfe by bracketing: LBFGS++'s LineSearchBracketing,
// TrajOptOptions::lbfgs_bracketing), past 3, delta 1e-6 (opt_accuracy), memory 16 where SUPER's is
// 256 (docs/baselines.md "SUPER's backup": the two-loop over 256 pairs cost more than the
// 8-variable cost); SUPER's run has no cap, ours stops at 2 000 evaluations.
TrajOptOptions JointBackupSolverSettings();

// SUPER's backup penalties (click_smooth_ros1.yaml `backup_traj` and `boundary`): corridor 1e6,
// speed and acceleration 1e5 on 5 m/s and 5 m/s^2, body rate and thrust 1e5 on the attitude limits,
// the thrust in newtons of SUPER's 1.64 kg (flatness/mass), smoothing 0.01, 12 nodes per piece.
SampledPenaltyOptions SupersBackupPenalties();

// Weights and limits (defaults: SUPER's click_smooth_ros1.yaml `backup_traj` and `boundary`).
struct JointBackupOptions {
  int pieces = 2;                  // piece_num
  double weight_time = 1200.0;     // penna_t (rho)
  double weight_branch = 1e5;      // penna_ts
  // The sampled penalties: limits (max_speed_mps, max_accel_mps2, attitude), weights, nodes.
  SampledPenaltyOptions penalties = SupersBackupPenalties();
  // The shortest initial duration [s]: SUPER's heuristic duration |v(te)| / amax vanishes at rest,
  // where MINCO's system degenerates (our guard, not SUPER's).
  double min_initial_duration_s = 0.05;
  // The L-BFGS run (JointBackupSolverSettings()).
  TrajOptOptions solver = JointBackupSolverSettings();
  // SUPER's acceptance: a run whose line search failed is no backup, and the result must pass
  // SUPER's node test (squared speed and acceleration, body rate, thrust). false: the returned
  // point goes to the caller's checks whatever the line search did (LegacyJointBackupOptions).
  bool supers_acceptance = true;
};

// The joint backup of the builds before SUPER's acceptance, thrust units and line search
// (SuperOptions::supers_backup false, the default until 2026-12-23): the thrust penalised in m/s^2, liblbfgs'
// backtracking weak-Wolfe search (memory 16, past 3, delta 1e-6, 2 000 evaluations), no node test,
// a run its line search ended handed on (docs/baselines.md "SUPER's backup").
JointBackupOptions LegacyJointBackupOptions();

struct JointBackupResult {
  // False when the problem was degenerate or the optimiser failed; the trajectory is then empty.
  bool ok = false;
  // The backup from ts (absolute time) to rest; its head state is the exploratory one's at ts.
  PiecewisePolynomial trajectory;
  // The branch time ts [s] and the backup's duration [s].
  double branch_s = 0.0;
  double duration_s = 0.0;
  double cost = 0.0;
  int evaluations = 0;
  // Largest face violation over the quadrature samples of the result [m] (SUPER logs none: its
  // `penalty_log(1)` is never updated).
  double max_corridor_violation_m = 0.0;
  // The result's node peaks (all faces evaluated).
  PenaltyPeaks peaks;
  std::string message;
};

// The number of optimisation variables of `options` (1 + 3 * pieces + 1).
int JointBackupDimension(const JointBackupOptions& options);
// True when `problem` can be optimised: an exploratory trajectory, te > t0 + 1e-6, a polytope with
// a face left after normalisation, a finite rest point, at least one piece.
bool JointBackupWellPosed(const JointBackupProblem& problem, const JointBackupOptions& options);
// SUPER's starting point of the variables (for tests and the optimiser); empty when not well posed.
std::vector<double> JointBackupInitialPoint(const JointBackupProblem& problem, const JointBackupOptions& options);
// The cost at x and its gradient (grad may be null). NaN when the problem is not well posed or
// MINCO's system cannot be solved.
double JointBackupCost(const JointBackupProblem& problem, const JointBackupOptions& options,
                       const std::vector<double>& x, std::vector<double>* grad);
// Minimise from SUPER's starting point.
JointBackupResult OptimizeJointBackup(const JointBackupProblem& problem, const JointBackupOptions& options);

}  // namespace spot::super
