// Both solvers are textbook log-barrier methods (Boyd & Vandenberghe, ch. 11) on tiny dense problems:
// the Chebyshev ball is an LP in (x, r); the MVIE is max log det L s.t. |L^T a_i| + a_i.c <= b_i with
// L lower triangular, 9 unknowns. Each centering step is a damped Newton step with a feasibility-
// preserving backtracking line search. Faces are normalised first so slacks are distances in metres.
#include "spot/corridor/ellipsoid.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>

namespace spot {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One barrier problem: value, gradient and Hessian of t * objective - sum log slack at z; returns
// false when z is outside the barrier's domain.
template <int D>
struct BarrierProblem {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  virtual ~BarrierProblem() = default;
  virtual bool eval(const Vec& z, double t, double* f, Vec* g, Mat* h) const = 0;
};

// Newton centering of the barrier problem at parameter t, in place. Returns false on numerical trouble.
template <int D>
bool Center(const BarrierProblem<D>& prob, double t, int max_steps, typename BarrierProblem<D>::Vec* z) {
  using Vec = typename BarrierProblem<D>::Vec;
  using Mat = typename BarrierProblem<D>::Mat;
  for (int step = 0; step < max_steps; ++step) {
    double f = 0.0;
    Vec g;
    Mat h;
    if (!prob.eval(*z, t, &f, &g, &h)) return false;
    h.diagonal().array() += 1e-14 * (1.0 + h.diagonal().cwiseAbs().maxCoeff());
    Eigen::LDLT<Mat> ldlt(h);
    if (ldlt.info() != Eigen::Success) return false;
    const Vec dz = -ldlt.solve(g);
    if (!dz.allFinite()) return false;
    const double decrement2 = -g.dot(dz);
    // Decreases below the roundoff of f cannot be verified by the line search: stop there.
    if (decrement2 < 1e-9 || decrement2 < 1e-14 * std::abs(f)) return true;
    double alpha = 1.0;
    double f_new = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      const Vec z_new = *z + alpha * dz;
      if (prob.eval(z_new, t, &f_new, nullptr, nullptr) && f_new <= f - 0.25 * alpha * decrement2) {
        *z = z_new;
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) return true;  // no further decrease possible at this precision
  }
  return true;
}

// Chebyshev ball LP: z = (x, r), minimise -t r - sum log(b_i - a_i x - r) (unit rows).
struct ChebyshevProblem final : BarrierProblem<4> {
  const HPolytope& poly;
  explicit ChebyshevProblem(const HPolytope& p) : poly(p) {}
  bool eval(const Vec& z, double t, double* f, Vec* g, Mat* h) const override {
    double val = -t * z(3);
    if (g) { g->setZero(); (*g)(3) = -t; }
    if (h) h->setZero();
    for (int i = 0; i < poly.num_faces(); ++i) {
      const double s = poly.b(i) - poly.A.row(i).dot(z.head<3>()) - z(3);
      if (!(s > 0.0)) return false;
      val -= std::log(s);
      if (g || h) {
        Vec w;
        w << poly.A.row(i).transpose(), 1.0;
        if (g) *g += w / s;
        if (h) *h += w * w.transpose() / (s * s);
      }
    }
    *f = val;
    return std::isfinite(val);
  }
};

// Index of L(j, k), j >= k, in the 6-vector of lower-triangular entries.
constexpr int LowerIndex(int j, int k) { return j * (j + 1) / 2 + k; }

// MVIE: z = (c, l), minimise -t sum log L_kk - sum log(b_i - a_i c - |L^T a_i|) (unit rows).
struct MvieProblem final : BarrierProblem<9> {
  const HPolytope& poly;
  explicit MvieProblem(const HPolytope& p) : poly(p) {}
  bool eval(const Vec& z, double t, double* f, Vec* g, Mat* h) const override {
    double val = 0.0;
    if (g) g->setZero();
    if (h) h->setZero();
    for (int k = 0; k < 3; ++k) {
      const double lkk = z(3 + LowerIndex(k, k));
      if (!(lkk > 0.0)) return false;
      val -= t * std::log(lkk);
      if (g) (*g)(3 + LowerIndex(k, k)) -= t / lkk;
      if (h) (*h)(3 + LowerIndex(k, k), 3 + LowerIndex(k, k)) += t / (lkk * lkk);
    }
    for (int i = 0; i < poly.num_faces(); ++i) {
      const Vec3 a = poly.A.row(i).transpose();
      // m maps the 6 entries of L to L^T a.
      Eigen::Matrix<double, 3, 6> m = Eigen::Matrix<double, 3, 6>::Zero();
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k <= j; ++k) m(k, LowerIndex(j, k)) = a(j);
      const Vec3 la = m * z.tail<6>();
      const double norm = la.norm();
      const double s = poly.b(i) - a.dot(z.head<3>()) - norm;
      if (!(s > 0.0) || !(norm > 0.0)) return false;
      val -= std::log(s);
      if (g || h) {
        const Vec3 unit = la / norm;
        Vec u;
        u << a, m.transpose() * unit;
        if (g) *g += u / s;
        if (h) {
          *h += u * u.transpose() / (s * s);
          const Mat3 proj = Mat3::Identity() - unit * unit.transpose();
          h->bottomRightCorner<6, 6>() += m.transpose() * proj * m / (norm * s);
        }
      }
    }
    *f = val;
    return std::isfinite(val);
  }
};

}  // namespace

double Ellipsoid::volume() const { return 4.0 / 3.0 * kPi * std::abs(L.determinant()); }

Vec3 Ellipsoid::radii() const {
  Eigen::JacobiSVD<Mat3> svd(L);
  Vec3 s = svd.singularValues();
  std::sort(s.data(), s.data() + 3);
  return s;
}

double Ellipsoid::metric_distance(const Vec3& p) const {
  return L.triangularView<Eigen::Lower>().solve(p - center).norm();
}

bool Ellipsoid::contains(const Vec3& p, double tol) const { return metric_distance(p) <= 1.0 + tol; }

const char* to_string(MvieStatus s) {
  switch (s) {
    case MvieStatus::kSuccess: return "success";
    case MvieStatus::kEmptyPolytope: return "empty_polytope";
    case MvieStatus::kUnbounded: return "unbounded";
    case MvieStatus::kIterationLimit: return "iteration_limit";
    case MvieStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

ChebyshevResult ChebyshevCenter(const HPolytope& poly_in, const MvieOptions& options) {
  ChebyshevResult out;
  const HPolytope poly = poly_in.normalized();
  const int m = poly.num_faces();
  if (m < 4 || !poly.A.allFinite() || !poly.b.allFinite()) {
    out.status = m < 4 ? MvieStatus::kUnbounded : MvieStatus::kNumericalFailure;
    return out;
  }
  // Start at the origin of the faces' offsets with a radius that makes every slack 1.
  ChebyshevProblem prob(poly);
  Eigen::Matrix<double, 4, 1> z = Eigen::Matrix<double, 4, 1>::Zero();
  z(3) = poly.b.minCoeff() - 1.0;
  double t = 1.0;
  out.status = MvieStatus::kIterationLimit;
  for (int outer = 0; outer < options.max_outer_iterations; ++outer) {
    if (!Center(prob, t, options.max_newton_steps, &z)) {
      out.status = MvieStatus::kNumericalFailure;
      return out;
    }
    if (z(3) > 1e9) {
      out.status = MvieStatus::kUnbounded;
      return out;
    }
    const double gap = m / t;  // r* <= r + gap
    if (z(3) + gap <= 0.0) {
      out.status = MvieStatus::kEmptyPolytope;
      break;
    }
    if (gap < options.gap_tolerance) {
      out.status = MvieStatus::kSuccess;
      break;
    }
    t *= options.barrier_growth;
  }
  out.center = z.head<3>();
  out.radius_m = z(3);
  if (out.radius_m <= 0.0) out.status = MvieStatus::kEmptyPolytope;
  return out;
}

MvieResult MaxVolumeInscribedEllipsoid(const HPolytope& poly_in, const MvieOptions& options) {
  MvieResult out;
  const HPolytope poly = poly_in.normalized();
  MvieOptions cheb_options = options;
  cheb_options.gap_tolerance = 1e-3;  // only an interior point is needed
  const ChebyshevResult cheb = ChebyshevCenter(poly, cheb_options);
  if (cheb.status == MvieStatus::kEmptyPolytope || cheb.status == MvieStatus::kUnbounded ||
      cheb.status == MvieStatus::kNumericalFailure) {
    out.status = cheb.status;
    return out;
  }
  const int m = poly.num_faces();
  MvieProblem prob(poly);
  Eigen::Matrix<double, 9, 1> z = Eigen::Matrix<double, 9, 1>::Zero();
  z.head<3>() = cheb.center;
  for (int k = 0; k < 3; ++k) z(3 + LowerIndex(k, k)) = 0.9 * cheb.radius_m;
  double t = 1.0;
  out.status = MvieStatus::kIterationLimit;
  for (int outer = 0; outer < options.max_outer_iterations; ++outer) {
    out.iterations = outer + 1;
    if (!Center(prob, t, options.max_newton_steps, &z)) {
      out.status = MvieStatus::kNumericalFailure;
      return out;
    }
    if (m / t < options.gap_tolerance) {
      out.status = MvieStatus::kSuccess;
      break;
    }
    t *= options.barrier_growth;
  }
  out.ellipsoid.center = z.head<3>();
  out.ellipsoid.L.setZero();
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k <= j; ++k) out.ellipsoid.L(j, k) = z(3 + LowerIndex(j, k));
  return out;
}

}  // namespace spot
