// FIRI's maximum-volume inscribed ellipsoid, as SPOT's and SUPER's code compute it between CIRI's
// rounds (GCOPTER's `firi.hpp` / SUPER's `mvie.cpp`, `MVIE::maxVolInsEllipsoid`; docs/algorithms.md
// "MVIE"). Written from the method's description: the shifted and scaled faces, the Cholesky-like
// parametrisation with squared diagonal, the cubic smoothed L1 of the face violations, and the L-BFGS
// settings of that code (memory 18, no gradient test, past 3, delta 1e-2, smallest step 1e-32, the
// Lewis-Overton bracketing line search: LBFGS++'s LineSearchBracketing, as for SUPER's optimisers).
#include <LBFGS.h>
#include <LBFGSpp/LineSearchBracketing.h>

#include <cfloat>
#include <cmath>
#include <exception>
#include <vector>

#include "spot/corridor/ellipsoid.hpp"

namespace spot {
namespace {

// FIRI's smoothed L1 of x with width mu: 0 below 0, x - mu / 2 above mu, a cubic between
// (C1 at both ends). Returns false (nothing added) for x < 0.
bool SmoothedL1(double mu, double x, double* f, double* df) {
  if (x < 0.0) return false;
  if (x > mu) {
    *f = x - 0.5 * mu;
    *df = 1.0;
    return true;
  }
  const double xdmu = x / mu, sq = xdmu * xdmu, mumxd2 = mu - 0.5 * x;
  *f = mumxd2 * sq * xdmu;
  *df = sq * (-0.5 * xdmu + 3.0 * mumxd2 / mu);
  return true;
}

// The cost of FIRI's MVIE at x = (p, d, e): p the centre (shifted), d the square roots of L's
// diagonal minus DBL_EPSILON, e = (L10, L21, L20); faces A_i y <= 1 (rows of `a`, M x 3).
struct FiriCost {
  const Eigen::Matrix<double, Eigen::Dynamic, 3>* a;
  double mu;
  double weight;

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
    const Eigen::Matrix<double, Eigen::Dynamic, 3>& A = *a;
    const double px = x(0), py = x(1), pz = x(2);
    const double l00 = x(3) * x(3) + DBL_EPSILON, l11 = x(4) * x(4) + DBL_EPSILON, l22 = x(5) * x(5) + DBL_EPSILON;
    const double l10 = x(6), l21 = x(7), l20 = x(8);
    double cost = 0.0;
    double gp0 = 0.0, gp1 = 0.0, gp2 = 0.0, gd0 = 0.0, gd1 = 0.0, gd2 = 0.0, ge0 = 0.0, ge1 = 0.0, ge2 = 0.0;
    for (int i = 0; i < A.rows(); ++i) {
      const double ax = A(i, 0), ay = A(i, 1), az = A(i, 2);
      // (A L)_i: row i of A times L.
      const double al0 = ax * l00 + ay * l10 + az * l20;
      const double al1 = ay * l11 + az * l21;
      const double al2 = az * l22;
      const double norm = std::sqrt(al0 * al0 + al1 * al1 + al2 * al2);
      double c = 0.0, dc = 0.0;
      if (!SmoothedL1(mu, norm + ax * px + ay * py + az * pz - 1.0, &c, &dc)) continue;
      cost += c;
      const double vx = dc * ax, vy = dc * ay, vz = dc * az;
      const double u0 = al0 / norm, u1 = al1 / norm, u2 = al2 / norm;
      gp0 += vx;
      gp1 += vy;
      gp2 += vz;
      gd0 += u0 * vx;
      gd1 += u1 * vy;
      gd2 += u2 * vz;
      ge0 += u0 * vy;  // d (A L)_i0 / d L10 = a_y
      ge1 += u1 * vz;  // d (A L)_i1 / d L21 = a_z
      ge2 += u0 * vz;  // d (A L)_i0 / d L20 = a_z
    }
    cost *= weight;
    cost -= std::log(l00) + std::log(l11) + std::log(l22);
    grad(0) = weight * gp0;
    grad(1) = weight * gp1;
    grad(2) = weight * gp2;
    grad(3) = (weight * gd0 - 1.0 / l00) * 2.0 * x(3);
    grad(4) = (weight * gd1 - 1.0 / l11) * 2.0 * x(4);
    grad(5) = (weight * gd2 - 1.0 / l22) * 2.0 * x(5);
    grad(6) = weight * ge0;
    grad(7) = weight * ge1;
    grad(8) = weight * ge2;
    return cost;
  }
};

}  // namespace

double firi_detail::Cost(const Eigen::Matrix<double, Eigen::Dynamic, 3>& a, double mu, double weight,
                         const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  FiriCost cost{&a, mu, weight};
  grad->resize(9);
  return cost(x, *grad);
}

MvieResult FiriInscribedEllipsoid(const HPolytope& poly_in, const Ellipsoid& start, const MvieOptions& options) {
  MvieResult out;
  const HPolytope poly = poly_in.normalized();
  // The interior point: the Chebyshev LP's optimum, as FIRI's code takes SDLP's deepest point.
  ChebyshevResult cheb;
  if (!mvie_detail::InteriorPoint(poly, &cheb)) {
    out.status = cheb.status;
    return out;
  }
  if (!start.center.allFinite() || !start.L.allFinite()) return out;  // kNumericalFailure
  const Vec3 interior = cheb.center;
  // Face i as A_i y <= 1 in y = x - interior (every slack b_i - a_i interior > 0 there).
  const int m = poly.num_faces();
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(m, 3);
  for (int i = 0; i < m; ++i) a.row(i) = poly.A.row(i) / (poly.b(i) - poly.A.row(i).dot(interior));
  // From the start ellipsoid: its lower-triangular factor is the Cholesky factor of L L^T that
  // FIRI's code computes from (R, r).
  Eigen::VectorXd x(9);
  x.head<3>() = start.center - interior;
  x(3) = std::sqrt(std::abs(start.L(0, 0)));
  x(4) = std::sqrt(std::abs(start.L(1, 1)));
  x(5) = std::sqrt(std::abs(start.L(2, 2)));
  x(6) = start.L(1, 0);
  x(7) = start.L(2, 1);
  x(8) = start.L(2, 0);
  LBFGSpp::LBFGSParam<double> p;
  p.m = std::max(1, options.firi_memory);
  p.epsilon = 0.0;  // FIRI's g_epsilon = 0: no gradient test
  p.epsilon_rel = 0.0;
  p.past = std::max(1, options.firi_past);
  p.delta = options.firi_delta;
  p.max_iterations = std::max(1, options.firi_max_iterations);
  p.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;  // weak Wolfe, as GCOPTER's lbfgs
  p.max_linesearch = 64;
  p.min_step = 1e-32;
  FiriCost cost{&a, options.firi_smoothing, options.firi_penalty_weight};
  double fx = 0.0;
  int iterations = 0;
  try {
    LBFGSpp::LBFGSSolver<double, LBFGSpp::LineSearchBracketing> solver(p);
    iterations = solver.minimize(cost, x, fx);
  } catch (const std::exception&) {
    out.status = MvieStatus::kNumericalFailure;  // the line search failed: FIRI's code fails too
    return out;
  }
  if (!x.allFinite() || !std::isfinite(fx)) return out;  // kNumericalFailure
  out.iterations = iterations;
  out.status = iterations >= p.max_iterations ? MvieStatus::kIterationLimit : MvieStatus::kSuccess;
  out.ellipsoid.center = x.head<3>() + interior;
  out.ellipsoid.L.setZero();
  out.ellipsoid.L(0, 0) = x(3) * x(3);
  out.ellipsoid.L(1, 1) = x(4) * x(4);
  out.ellipsoid.L(2, 2) = x(5) * x(5);
  out.ellipsoid.L(1, 0) = x(6);
  out.ellipsoid.L(2, 1) = x(7);
  out.ellipsoid.L(2, 0) = x(8);
  return out;
}

}  // namespace spot
