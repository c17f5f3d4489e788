// Trajectory optimisation inside a corridor (SPOT paper Sec. III-D, eq. (5); docs/spot.md
// "Trajectory" and §8; GCOPTER-style).
//
// Durations are fixed (SPOT: from the ST-RRT* node times); only the N-1 interior waypoints are
// optimised. Waypoint i (between pieces i and i+1) is q_i = sum_k v_k xi_k^2 / |xi|^2 over the
// vertices v_k of polytope_i n polytope_{i+1}, so it can never leave that intersection. The cost is
//   J = J_s (control effort, MINCO) + sum over pieces and 16 + 1 trapezoidal quadrature samples of
//       w_c * sum_faces L1mu(A_h p - b_h)  +  w_d * (L1mu(|v|^2 - vmax^2) + L1mu(|a|^2 - amax^2)
//       [+ L1mu(|j|^2 - jmax^2)])  (times the sample's time weight),
// where piece i is checked against its own polytope i and L1mu is the C1 smoothed L1 penalty.
// Minimised by L-BFGS with a deterministic evaluation cap: NLopt LD_LBFGS (default), liblbfgs or
// LBFGS++ (TrajOptOptions::backend; results/bench/optimizer.md compares them).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "spot/core/hpolytope.hpp"
#include "spot/core/piecewise_polynomial.hpp"
#include "spot/core/state.hpp"

namespace spot {

// Outcome of an optimisation.
enum class TrajOptStatus {
  kSuccess,           // converged (or the iteration cap was hit with a finite result)
  kInvalidInput,      // sizes disagree, non-positive durations, NaN in input, order not 3/4
  kNoVertices,        // an intersection of consecutive polytopes is empty
  kInfeasibleStart,   // the MINCO system could not be solved at the initial point
  kNumericalFailure,  // NaN cost/gradient or the optimiser failed
  kNoProgress,        // the optimiser stopped without any improvement over the start
};
// Name of a status.
const char* to_string(TrajOptStatus s);

// The L-BFGS implementation that minimises the cost (all share the cost and gradient code).
//   kNlopt    NLopt's LD_LBFGS (C API): ftol_rel = relative_tolerance, maxeval = max_evaluations,
//             vector storage = lbfgs_memory; its own line search.
//   kLiblbfgs liblbfgs 1.10 (the C library GCOPTER's lbfgs.hpp derives from): m = lbfgs_memory,
//             past = lbfgs_past (1 by default: the same one-iteration relative decrease as ftol_rel)
//             and delta = relative_tolerance, no gradient-norm test (epsilon 0, as GCOPTER's
//             g_epsilon = 0), backtracking
//             line search on the regular (weak) Wolfe conditions, ftol 1e-4 and wolfe 0.9: the
//             conditions and constants of GCOPTER's lbfgs.hpp (whose Lewis-Overton search also
//             expands the step; liblbfgs' default More-Thuente search failed with rounding errors
//             far from the optimum on recorded SUPER problems, results/bench/optimizer.md).
//   kLbfgspp  LBFGS++ 0.1 (Eigen): m = lbfgs_memory, past = lbfgs_past and delta =
//             relative_tolerance, no gradient-norm test, backtracking line search accepting on the strong Wolfe conditions.
// For every backend max_evaluations is a hard count of cost evaluations and the stall stop below
// is applied to the same sequence of evaluations; liblbfgs and LBFGS++ return the best point they
// evaluated.
enum class LbfgsBackend { kNlopt, kLiblbfgs, kLbfgspp };
// Name of a backend: "nlopt", "liblbfgs", "lbfgspp".
const char* to_string(LbfgsBackend b);
// The backend of that name (to_string's inverse); nullopt for any other text.
std::optional<LbfgsBackend> LbfgsBackendNamed(std::string_view name);

struct TrajOptProblem;
struct TrajOptResult;
// Observer of OptimizeInCorridor: called once per call, after the optimisation, with the call's
// complete input (options without the observer) and its result. It must not throw.
using TrajOptObserver = std::function<void(const TrajOptProblem& problem, const TrajOptResult& result)>;

// Options of OptimizeInCorridor. Defaults are SPOT's (docs/spot.md).
struct TrajOptOptions {
  // MINCO order: 3 = minimum jerk (SPOT), 4 = minimum snap (SUPER).
  int order = 3;
  // Speed limit [m/s].
  double max_speed_mps = 1.0;
  // Acceleration limit [m/s^2].
  double max_accel_mps2 = 2.0;
  // Jerk limit [m/s^3]; <= 0 disables the jerk penalty (SPOT has none, SUPER uses 120).
  double max_jerk_mps3 = 0.0;
  // Weight of the control effort [dimensionless].
  double weight_energy = 1.0;
  // Weight of the speed/acceleration/jerk penalties (SPOT's code: 1e4, docs/spot.md).
  double weight_dynamics = 1e4;
  // Weight of the corridor penalty (SPOT's code: 1e5).
  double weight_corridor = 1e5;
  // Smoothing width mu of the smoothed L1 penalty (SPOT's code: 0.6) [penalty units].
  double smoothing = 0.6;
  // Quadrature intervals per piece (16 -> 17 trapezoidal samples).
  int quadrature_per_piece = 16;
  // L-BFGS memory.
  int lbfgs_memory = 16;
  // Relative tolerance on the cost (NLopt ftol_rel).
  double relative_tolerance = 1e-6;
  // Cap on cost evaluations [count] (deterministic budget).
  int max_evaluations = 400;
  // Stall stop (a past-window test like liblbfgs' `past`/`delta`, which GCOPTER uses): stop once
  // the best cost of the last stall_evaluations evaluations improved on the best before them by
  // less than stall_relative * |best|, and return the best point evaluated. 0 disables it (then
  // only NLopt's ftol_rel and the evaluation cap stop the run, as before).
  int stall_evaluations = 0;
  // Relative improvement below which a window of stall_evaluations counts as stalled [-].
  double stall_relative = 0.0;
  // liblbfgs and LBFGS++ only: the relative-decrease test compares the cost with the one this many
  // iterations back (their `past`; GCOPTER's and SUPER's lbfgs.hpp use 3, our corridor optimiser 1).
  int lbfgs_past = 1;
  // LBFGS++ only: the line search of GCOPTER's and SUPER's lbfgs.hpp (Lewis and Overton's weak
  // Wolfe search: expand the step by 2 until the conditions bracket it, then bisect; at most 64
  // trials, smallest step 1e-32), LBFGS++'s LineSearchBracketing, instead of its backtracking
  // strong-Wolfe search. liblbfgs' backtracking Wolfe search does not keep a bracket: on SUPER's
  // stiff penalties (weight 5e6, smoothing 0.01) it alternates halving and 2.1x until it gives up.
  bool lbfgs_bracketing = false;
  // The L-BFGS implementation (see LbfgsBackend).
  LbfgsBackend backend = LbfgsBackend::kNlopt;
  // Optional observer of every call (tools that record problems); empty: none. Never changes the
  // result.
  TrajOptObserver observer;
};

// SPOT's solver settings on top of `base` (everything but the L-BFGS bookkeeping and the stopping
// rule is kept): L-BFGS memory 8 pairs and the stall stop over 20 evaluations at 1e-3. See
// results/bench/profile.md for why (the run used to creep 0.2 % over its last 300 evaluations).
TrajOptOptions SpotSolverSettings(TrajOptOptions base = {});

// Result of OptimizeInCorridor.
struct TrajOptResult {
  TrajOptStatus status = TrajOptStatus::kInvalidInput;
  // The optimised trajectory, absolute time from start.t_s (set unless the input was invalid).
  PiecewisePolynomial trajectory;
  // Final cost.
  double cost = 0.0;
  // Cost evaluations used.
  int evaluations = 0;
  // Largest corridor violation over the quadrature samples [m] (<= 0 inside).
  double max_corridor_violation_m = 0.0;
  // Largest speed over the quadrature samples [m/s].
  double max_speed_mps = 0.0;
  // Why it failed, empty on success.
  std::string message;
};

// One complete input of OptimizeInCorridor (what an observer sees, what a recorded problem holds).
struct TrajOptProblem {
  State start;
  State goal;
  Corridor corridor;
  std::vector<double> durations_s;
  std::vector<Vec3> initial_waypoints;
  TrajOptOptions options;
};

// Optimise an N-piece trajectory from `start` to `goal` (p, v, a; j too when order = 4) with piece
// i inside corridor[i] over durations_s[i]; `initial_waypoints` (N-1) seed the waypoints (each is
// moved to the nearest convex combination of its intersection's vertices). N = corridor.size().
TrajOptResult OptimizeInCorridor(const State& start, const State& goal, const Corridor& corridor,
                                 const std::vector<double>& durations_s,
                                 const std::vector<Vec3>& initial_waypoints,
                                 const TrajOptOptions& options = {});
// The same for a problem held in one struct.
TrajOptResult OptimizeInCorridor(const TrajOptProblem& problem);

}  // namespace spot
