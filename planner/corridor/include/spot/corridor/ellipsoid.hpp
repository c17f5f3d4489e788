// Ellipsoids, the maximum-volume inscribed ellipsoid (MVIE) of an H-polytope and its Chebyshev centre.
//
// Used by the CIRI convex decomposition (SUPER, Ren et al. 2025; FIRI, Wang et al. 2024; SPOT paper
// Sec. III-C): each iteration grows the largest ellipsoid inside the current polytope and rebuilds the
// polytope in that ellipsoid's metric. Both solvers are log-barrier interior-point methods with damped
// Newton steps on tiny dense systems (9 unknowns for the MVIE, 4 for the Chebyshev centre); their
// budgets are iteration counts, so results are deterministic.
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

// Options of the barrier solvers.
struct MvieOptions {
  // Stop when the barrier duality gap (faces / t) is below this [dimensionless; relative for MVIE].
  double gap_tolerance = 1e-9;
  // Barrier parameter growth per outer iteration.
  double barrier_growth = 8.0;
  // Newton steps per centering, at most.
  int max_newton_steps = 50;
  // Outer (barrier) iterations, at most.
  int max_outer_iterations = 40;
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
  // Outer barrier iterations used.
  int iterations = 0;
};

// Maximum-volume ellipsoid inscribed in the bounded polytope {A x <= b}:
//   max log det L  s.t.  |L^T A_i| + A_i c <= b_i  for every face i
// (John ellipsoid; the problem is convex). Solved by a log-barrier method with damped Newton steps,
// started from the Chebyshev ball (computed here). Affine-equivariant up to the tolerance.
MvieResult MaxVolumeInscribedEllipsoid(const HPolytope& poly, const MvieOptions& options = {});

}  // namespace spot
