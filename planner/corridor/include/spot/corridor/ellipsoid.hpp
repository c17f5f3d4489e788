// Ellipsoids, the maximum-volume inscribed ellipsoid (MVIE) of an H-polytope and its Chebyshev centre.
//
// Used by the CIRI convex decomposition (SUPER, Ren et al. 2025; FIRI, Wang et al. 2024; SPOT paper
// Sec. III-C): each iteration grows the largest ellipsoid inside the current polytope and rebuilds the
// polytope in that ellipsoid's metric. The exact solvers are log-barrier interior-point methods with
// damped Newton steps on tiny dense systems (9 unknowns for the MVIE, 4 for the Chebyshev centre);
// FiriInscribedEllipsoid is the L-BFGS run of SPOT's and SUPER's code (firi_mvie.cpp). Every budget
// is an iteration count, so results are deterministic.
#pragma once

#include <string>

#include "spot/core/hpolytope.hpp"
#include "spot/core/types.hpp"

namespace spot {

// The ellipsoid {center + L u : |u| <= 1}; L is lower triangular with a positive diagonal (L L^T is
// the shape matrix). An ellipsoid with L = r I is the ball of radius r.
struct Ellipsoid {
  // Centre, world frame [m].
  Vec3 center = Vec3::Zero();
  // Lower-triangular factor [m].
  Mat3 L = Mat3::Identity();

  // Volume [m^3] (4/3 pi det L).
  double volume() const;
  // Semi-axis lengths, ascending [m] (singular values of L).
  Vec3 radii() const;
  // |L^{-1} (p - center)|: 1 on the surface, < 1 inside.
  double metric_distance(const Vec3& p) const;
  // True when p lies inside (metric distance <= 1 + tol).
  bool contains(const Vec3& p, double tol = 0.0) const;
};

// Outcome of the MVIE and Chebyshev solvers.
enum class MvieStatus {
  kSuccess,         // converged (duality gap below tolerance)
  kEmptyPolytope,   // no interior point: the polytope is empty or flat
  kUnbounded,       // the polytope is unbounded
  kIterationLimit,  // budget spent before the gap closed (the result is still feasible)
  kNumericalFailure,  // NaN or singular Newton system
};
// Name of a status.
const char* to_string(MvieStatus s);

// The MVIE solver CIRI runs between its rounds (ciri.cpp).
enum class MvieSolver {
  // The exact John ellipsoid by the barrier method (MaxVolumeInscribedEllipsoid, gap_tolerance):
  // the default.
  kBarrier,
  // SPOT's and SUPER's code (FIRI, GCOPTER: `MVIE::maxVolInsEllipsoid`): L-BFGS on a smoothed
  // penalty of the faces, from the current ellipsoid, stopped by a loose relative decrease
  // (FiriInscribedEllipsoid). Measured, not yet the default (docs/deviations.md "CIRI").
  kFiri,
};

// Options of the solvers.
struct MvieOptions {
  // Stop when the barrier duality gap (faces / t) is below this [dimensionless; relative for MVIE].
  double gap_tolerance = 1e-9;
  // Barrier parameter growth per outer iteration.
  double barrier_growth = 8.0;
  // Newton steps per centering, at most.
  int max_newton_steps = 50;
  // Outer (barrier) iterations, at most.
  int max_outer_iterations = 40;
  // Which MVIE CIRI runs.
  MvieSolver solver = MvieSolver::kBarrier;
  // FIRI's settings as SPOT's and SUPER's code set them (docs/algorithms.md "MVIE"): L-BFGS memory,
  // the relative-decrease test over `firi_past` iterations at `firi_delta`, the smoothed-L1 width
  // and the weight of the face penalty.
  int firi_memory = 18;
  int firi_past = 3;
  double firi_delta = 1e-2;
  double firi_smoothing = 1e-2;
  double firi_penalty_weight = 1e3;
  // L-BFGS iterations, at most (a count budget; FIRI's code has none): kIterationLimit beyond.
  int firi_max_iterations = 1000;
};

// Result of ChebyshevCenter.
struct ChebyshevResult {
  MvieStatus status = MvieStatus::kNumericalFailure;
  // Centre of the largest inscribed ball [m].
  Vec3 center = Vec3::Zero();
  // Its radius [m]; <= 0 when the polytope has no interior.
  double radius_m = 0.0;
};

// Largest ball inside {A x <= b} (the LP max r s.t. A_i x + r |A_i| <= b_i) by a barrier method
// started from an arbitrary point. Needs no interior point; reports kEmptyPolytope when r <= 0.
// The polytope must be bounded (a box face set is enough); unbounded gives kUnbounded.
ChebyshevResult ChebyshevCenter(const HPolytope& poly, const MvieOptions& options = {});

// Result of MaxVolumeInscribedEllipsoid.
struct MvieResult {
  MvieStatus status = MvieStatus::kNumericalFailure;
  // The ellipsoid (valid unless status is kEmptyPolytope / kUnbounded / kNumericalFailure).
  Ellipsoid ellipsoid;
  // Outer barrier iterations used (FiriInscribedEllipsoid: L-BFGS iterations).
  int iterations = 0;
};

// Maximum-volume ellipsoid inscribed in the bounded polytope {A x <= b}:
//   max log det L  s.t.  |L^T A_i| + A_i c <= b_i  for every face i
// (John ellipsoid; the problem is convex). Solved by a log-barrier method with damped Newton steps,
// started from the Chebyshev ball (computed here). Affine-equivariant up to the tolerance.
MvieResult MaxVolumeInscribedEllipsoid(const HPolytope& poly, const MvieOptions& options = {});

// FIRI's MVIE (Wang et al., "Fast Iterative Region Inflation", T-RO 2024; GCOPTER's and SUPER's
// `maxVolInsEllipsoid`, which SPOT's code runs): the polytope is shifted to an interior point (the
// Chebyshev LP's optimum, here as SDLP's deepest point there) and scaled so that face i reads
// A_i y <= 1; the ellipsoid {p + L u}, L lower triangular with diagonal d_k^2 + DBL_EPSILON, is
// found by minimising -log det L + w sum smoothedL1(|L^T A_i| + A_i p - 1) with L-BFGS from
// `start`, until the cost fell by less than firi_delta (relative) over firi_past iterations. The
// result is near the John ellipsoid, not it: a face may be crossed by up to about the smoothing
// width. kNumericalFailure when the line search fails (FIRI's code then fails the polytope),
// kEmptyPolytope / kUnbounded as the Chebyshev centre reports them.
MvieResult FiriInscribedEllipsoid(const HPolytope& poly, const Ellipsoid& start, const MvieOptions& options = {});

namespace mvie_detail {
// Both MVIE solvers' interior point: the Chebyshev LP's exact optimum for the unit-row polytope
// (LargestInscribedBall; an extreme point of the deepest set when it is not a single point, as
// SDLP's). False, with its status, when there is none.
bool InteriorPoint(const HPolytope& unit_faces, ChebyshevResult* cheb);
}  // namespace mvie_detail

namespace firi_detail {
// FIRI's cost at x = (p, d, e) for faces a_i y <= 1 (rows of a): -sum log L_kk + weight sum
// smoothedL1_mu(|L^T a_i| + a_i p - 1), L_kk = d_k^2 + DBL_EPSILON, (L10, L21, L20) = e; its
// gradient into grad (9 values). For tests.
double Cost(const Eigen::Matrix<double, Eigen::Dynamic, 3>& a, double mu, double weight, const Eigen::VectorXd& x,
            Eigen::VectorXd* grad);
}  // namespace firi_detail

}  // namespace spot
