// Both solvers are textbook log-barrier methods (Boyd & Vandenberghe, ch. 11) on tiny dense problems:
// the Chebyshev ball is an LP in (x, r); the MVIE is max log det L s.t. |L^T a_i| + a_i.c <= b_i with
// L lower triangular, 9 unknowns. Each centering step is a damped Newton step with a feasibility-
// preserving backtracking line search. Faces are normalised first so slacks are distances in metres.
#include "spot/corridor/ellipsoid.hpp"
#include "spot/core/polytope_vertices.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <cstring>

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
    // As in MvieProblem: slacks multiplied, logged when the product leaves [1e-150, 1e150].
    double slack_product = 1.0;
    double hv[4][4] = {};
    for (int i = 0; i < poly.num_faces(); ++i) {
      const double w[4] = {poly.A(i, 0), poly.A(i, 1), poly.A(i, 2), 1.0};
      const double s = poly.b(i) - (w[0] * z(0) + w[1] * z(1) + w[2] * z(2)) - z(3);
      if (!(s > 0.0)) return false;
      slack_product *= s;
      if (!(slack_product > 1e-150 && slack_product < 1e150)) {
        val -= std::log(slack_product);
        slack_product = 1.0;
      }
      const double inv_s = 1.0 / s;
      if (g) {
        for (int r = 0; r < 4; ++r) (*g)(r) += w[r] * inv_s;
      }
      if (h) {
        const double c = inv_s * inv_s;
        for (int r = 0; r < 4; ++r)
          for (int q = 0; q <= r; ++q) hv[r][q] += w[r] * c * w[q];
      }
    }
    val -= std::log(slack_product);
    if (h) {
      for (int r = 0; r < 4; ++r)
        for (int q = 0; q <= r; ++q) (*h)(r, q) = (*h)(q, r) = hv[r][q];
    }
    *f = val;
    return std::isfinite(val);
  }
};

// Two doubles as one vector (GCC/Clang vector extension): element-wise IEEE arithmetic, as scalar.
typedef double Pair __attribute__((vector_size(16)));
inline Pair LoadPair(const double* p) {
  Pair v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void StorePair(double* p, const Pair& v) { std::memcpy(p, &v, sizeof v); }

// Index of L(j, k), j >= k, in the 6-vector of lower-triangular entries.
constexpr int LowerIndex(int j, int k) { return j * (j + 1) / 2 + k; }

// MVIE: z = (c, l), minimise -t sum log L_kk - sum log(b_i - a_i c - |L^T a_i|) (unit rows).
//
// Per face, with m the 3 x 6 map l -> L^T a (m(k, (j,k)) = a_j), w = m^T (L^T a / |L^T a|) and
// u = (a, w): gradient u / s; Hessian u u^T / s^2 + m^T (I - unit unit^T) m / (|L^T a| s). Since
// m^T m is a_j a_j' on the entries with equal k, the second term is (M0 - w w^T) / (|L^T a| s) with
// M0 built once per evaluation from S = sum a a^T / (|L^T a| s): the Hessian is two rank-one
// updates per face on its lower triangle (no dense 3 x 6 products), mirrored at the end.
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
    const double l00 = z(3), l10 = z(4), l11 = z(5), l20 = z(6), l21 = z(7), l22 = z(8);
    double sxx = 0.0, syx = 0.0, syy = 0.0, szx = 0.0, szy = 0.0, szz = 0.0;  // S, lower
    // Products of slacks, logged when they leave [1e-150, 1e150] (one log per several faces).
    double slack_product = 1.0;
    // Rows padded to 10 (see the Hessian updates below); the upper triangle is never read.
    alignas(16) double hv[9][10] = {};
    for (int i = 0; i < poly.num_faces(); ++i) {
      const double ax = poly.A(i, 0), ay = poly.A(i, 1), az = poly.A(i, 2);
      // L^T a.
      const double la0 = l00 * ax + l10 * ay + l20 * az;
      const double la1 = l11 * ay + l21 * az;
      const double la2 = l22 * az;
      const double norm = std::sqrt(la0 * la0 + la1 * la1 + la2 * la2);
      const double s = poly.b(i) - (ax * z(0) + ay * z(1) + az * z(2)) - norm;
      if (!(s > 0.0) || !(norm > 0.0)) return false;
      slack_product *= s;
      if (!(slack_product > 1e-150 && slack_product < 1e150)) {
        val -= std::log(slack_product);
        slack_product = 1.0;
      }
      if (!g && !h) continue;
      const double u0 = la0 / norm, u1 = la1 / norm, u2 = la2 / norm;
      // u = (a, w), w indexed like l: (0,0), (1,0), (1,1), (2,0), (2,1), (2,2).
      alignas(16) const double u[10] = {ax, ay, az, ax * u0, ay * u0, ay * u1, az * u0, az * u1, az * u2, 0.0};
      const double inv_s = 1.0 / s;
      if (g) {
        for (int r = 0; r < 9; ++r) (*g)(r) += u[r] * inv_s;
      }
      if (h) {
        const double c1 = inv_s * inv_s;
        const double c2 = inv_s / norm;
        // hv[r][c] += ur1 u[c] (c <= r) and hv[r][c] -= ur2 u[c] (3 <= c <= r), two entries per
        // vector operation: the same IEEE product and sum per entry as the scalar loops, in the
        // same order per entry, so the same doubles. A row's last pair may spill into hv[r][r + 1]
        // (upper triangle, or the padding column), which is never read. With the scalar loops
        // this function was 9.82 M instructions in BM_Replay/spot's Initial call, now 6.50 M.
        for (int r = 0; r < 9; ++r) {
          const double ur1 = u[r] * c1;
          const Pair b1 = {ur1, ur1};
          for (int c = 0; c <= r; c += 2) StorePair(&hv[r][c], LoadPair(&hv[r][c]) + b1 * LoadPair(&u[c]));
        }
        for (int r = 3; r < 9; ++r) {
          const double ur2 = u[r] * c2;
          const Pair b2 = {ur2, ur2};
          for (int c = 3; c <= r; c += 2) StorePair(&hv[r][c], LoadPair(&hv[r][c]) - b2 * LoadPair(&u[c]));
        }
        sxx += c2 * ax * ax;
        syx += c2 * ay * ax;
        syy += c2 * ay * ay;
        szx += c2 * az * ax;
        szy += c2 * az * ay;
        szz += c2 * az * az;
      }
    }
    val -= std::log(slack_product);
    if (h) {
      // M0: entry ((j,k), (j',k)) += S(j, j') for every k <= min(j, j').
      const double sm[3][3] = {{sxx, syx, szx}, {syx, syy, szy}, {szx, szy, szz}};
      for (int j = 0; j < 3; ++j)
        for (int jp = 0; jp <= j; ++jp)
          for (int k = 0; k <= jp; ++k) hv[3 + LowerIndex(j, k)][3 + LowerIndex(jp, k)] += sm[j][jp];
      for (int r = 0; r < 9; ++r) {
        for (int c = 0; c <= r; ++c) {
          (*h)(r, c) += hv[r][c];
          if (c != r) (*h)(c, r) = (*h)(r, c);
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

// The exact LP (LargestInscribedBall's active-set simplex), as FIRI's code takes SDLP's optimal
// point of the same LP. It replaced the barrier centre to a gap of 1e-3 (ChebyshevCenter, about
// 106 000 instructions a call, 24 calls in BM_Replay/spot's Initial call): see
// docs/deviations.md "FIRI's interior point and the informed samples" for the cost and the paired
// comparison.
bool mvie_detail::InteriorPoint(const HPolytope& unit_faces, ChebyshevResult* cheb) {
  *cheb = ChebyshevResult{};
  const int m = unit_faces.num_faces();
  if (m < 4 || !unit_faces.A.allFinite() || !unit_faces.b.allFinite()) {
    cheb->status = m < 4 ? MvieStatus::kUnbounded : MvieStatus::kNumericalFailure;
    return false;
  }
  const ChebyshevBall ball = LargestInscribedBall(unit_faces);
  cheb->center = ball.center;
  cheb->radius_m = ball.radius_m;
  if (!ball.bounded) {
    cheb->status = MvieStatus::kUnbounded;
  } else if (!ball.center.allFinite() || !std::isfinite(ball.radius_m)) {
    cheb->status = MvieStatus::kNumericalFailure;
  } else {
    cheb->status = ball.radius_m > 0.0 ? MvieStatus::kSuccess : MvieStatus::kEmptyPolytope;
  }
  return cheb->status == MvieStatus::kSuccess;
}

MvieResult MaxVolumeInscribedEllipsoid(const HPolytope& poly_in, const MvieOptions& options) {
  MvieResult out;
  const HPolytope poly = poly_in.normalized();
  ChebyshevResult cheb;
  if (!mvie_detail::InteriorPoint(poly, &cheb)) {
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
