// Bit-for-bit checks of rewritten hot paths against their former code, kept here as the oracle:
// HPolytope::normalized and FromAabb (sized once instead of face by face), the MVIE and Chebyshev
// barriers' Hessian updates (two entries per vector operation instead of scalar loops) and
// WindowObstaclePoints with a box (scalar instead of Eigen expressions). Each rewrite claims the same operations per
// double, so the results must be identical, not merely close.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "spot/core/point_cloud.hpp"
#include "spot/corridor/ciri.hpp"
#include "spot/corridor/ellipsoid.hpp"
#include "spot/corridor/st_corridor.hpp"
#include "test_util.hpp"

namespace spot {
namespace {

bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

template <typename M>
bool SameBits(const M& x, const M& y) {
  if (x.rows() != y.rows() || x.cols() != y.cols()) return false;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index j = 0; j < x.cols(); ++j)
      if (!SameBits(x(i, j), y(i, j))) return false;
  return true;
}

// ---- The former code (verbatim but for names). ----

HPolytope FormerFromAabb(const Aabb& box) {
  HPolytope h;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = 1.0;
    h.add_halfspace(e, box.hi[k]);
    h.add_halfspace(-e, -box.lo[k]);
  }
  return h;
}

HPolytope FormerNormalized(const HPolytope& p) {
  HPolytope out;
  out.t_begin_s = p.t_begin_s;
  out.t_end_s = p.t_end_s;
  for (int i = 0; i < p.num_faces(); ++i) {
    const double n = p.A.row(i).norm();
    if (!(n > 1e-12)) continue;
    out.add_halfspace(p.A.row(i).transpose() / n, p.b(i) / n);
  }
  return out;
}

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

constexpr int LowerIndex(int j, int k) { return j * (j + 1) / 2 + k; }

bool FormerMvieEval(const HPolytope& poly, const Vec9& z, double t, double* f, Vec9* g, Mat9* h) {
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
  double sxx = 0.0, syx = 0.0, syy = 0.0, szx = 0.0, szy = 0.0, szz = 0.0;
  double slack_product = 1.0;
  double hv[9][9] = {};
  for (int i = 0; i < poly.num_faces(); ++i) {
    const double ax = poly.A(i, 0), ay = poly.A(i, 1), az = poly.A(i, 2);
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
    const double u[9] = {ax, ay, az, ax * u0, ay * u0, ay * u1, az * u0, az * u1, az * u2};
    const double inv_s = 1.0 / s;
    if (g) {
      for (int r = 0; r < 9; ++r) (*g)(r) += u[r] * inv_s;
    }
    if (h) {
      const double c1 = inv_s * inv_s;
      const double c2 = inv_s / norm;
      for (int r = 0; r < 9; ++r) {
        const double ur1 = u[r] * c1;
        for (int c = 0; c <= r; ++c) hv[r][c] += ur1 * u[c];
      }
      for (int r = 3; r < 9; ++r) {
        const double ur2 = u[r] * c2;
        for (int c = 3; c <= r; ++c) hv[r][c] -= ur2 * u[c];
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

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

bool FormerChebyshevEval(const HPolytope& poly, const Vec4& z, double t, double* f, Vec4* g, Mat4* h) {
  double val = -t * z(3);
  if (g) { g->setZero(); (*g)(3) = -t; }
  if (h) h->setZero();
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

template <int D, typename Eval>
bool FormerCenter(const Eval& eval, double t, int max_steps, Eigen::Matrix<double, D, 1>* z) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  for (int step = 0; step < max_steps; ++step) {
    double f = 0.0;
    Vec g;
    Mat h;
    if (!eval(*z, t, &f, &g, &h)) return false;
    h.diagonal().array() += 1e-14 * (1.0 + h.diagonal().cwiseAbs().maxCoeff());
    Eigen::LDLT<Mat> ldlt(h);
    if (ldlt.info() != Eigen::Success) return false;
    const Vec dz = -ldlt.solve(g);
    if (!dz.allFinite()) return false;
    const double decrement2 = -g.dot(dz);
    if (decrement2 < 1e-9 || decrement2 < 1e-14 * std::abs(f)) return true;
    double alpha = 1.0;
    double f_new = 0.0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      const Vec z_new = *z + alpha * dz;
      if (eval(z_new, t, &f_new, nullptr, nullptr) && f_new <= f - 0.25 * alpha * decrement2) {
        *z = z_new;
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) return true;
  }
  return true;
}

ChebyshevResult FormerChebyshev(const HPolytope& poly_in, const MvieOptions& options) {
  ChebyshevResult out;
  const HPolytope poly = FormerNormalized(poly_in);
  const int m = poly.num_faces();
  if (m < 4 || !poly.A.allFinite() || !poly.b.allFinite()) {
    out.status = m < 4 ? MvieStatus::kUnbounded : MvieStatus::kNumericalFailure;
    return out;
  }
  auto eval = [&](const Vec4& z, double t, double* f, Vec4* g, Mat4* h) {
    return FormerChebyshevEval(poly, z, t, f, g, h);
  };
  Vec4 z = Vec4::Zero();
  z(3) = poly.b.minCoeff() - 1.0;
  double t = 1.0;
  out.status = MvieStatus::kIterationLimit;
  for (int outer = 0; outer < options.max_outer_iterations; ++outer) {
    if (!FormerCenter<4>(eval, t, options.max_newton_steps, &z)) {
      out.status = MvieStatus::kNumericalFailure;
      return out;
    }
    if (z(3) > 1e9) {
      out.status = MvieStatus::kUnbounded;
      return out;
    }
    const double gap = m / t;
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

MvieResult FormerMvie(const HPolytope& poly_in, const MvieOptions& options) {
  MvieResult out;
  const HPolytope poly = FormerNormalized(poly_in);
  // The interior point is the current one (the exact LP since 2026-12-23, a deliberate change; the
  // barrier centre to a gap of 1e-3 before): this test is about the barrier's Hessian arithmetic.
  ChebyshevResult cheb;
  if (!mvie_detail::InteriorPoint(poly, &cheb)) {
    out.status = cheb.status;
    return out;
  }
  const int m = poly.num_faces();
  Vec9 z = Vec9::Zero();
  z.head<3>() = cheb.center;
  for (int k = 0; k < 3; ++k) z(3 + LowerIndex(k, k)) = 0.9 * cheb.radius_m;
  double t = 1.0;
  out.status = MvieStatus::kIterationLimit;
  for (int outer = 0; outer < options.max_outer_iterations; ++outer) {
    out.iterations = outer + 1;
    auto eval = [&](const Vec9& y, double tt, double* f, Vec9* g, Mat9* h) {
      return FormerMvieEval(poly, y, tt, f, g, h);
    };
    if (!FormerCenter<9>(eval, t, options.max_newton_steps, &z)) {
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

std::vector<Vec3> FormerWindowPoints(const PointCloud& cloud, double t0_s, double t1_s, double dt_s,
                                     const Aabb& box, double margin_m) {
  std::vector<double> times;
  const double step = dt_s > 0.0 ? dt_s : std::max(t1_s - t0_s, 1.0);
  for (int k = 0;; ++k) {
    const double t = t0_s + k * step;
    if (t >= t1_s - 1e-9) break;
    times.push_back(t);
  }
  times.push_back(t1_s);
  const Vec3 lo = box.lo.array() - margin_m;
  const Vec3 hi = box.hi.array() + margin_m;
  auto outside = [&](const Vec3& first, const Vec3& last) {
    if (!first.allFinite() || !last.allFinite()) return false;
    for (int a = 0; a < 3; ++a) {
      if (std::max(first[a], last[a]) <= lo[a] || std::min(first[a], last[a]) >= hi[a]) return true;
    }
    return false;
  };
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3 v = i < cloud.velocities.size() ? cloud.velocities[i] : Vec3::Zero();
    const bool moving = v.squaredNorm() != 0.0;
    const Vec3 first = moving ? Vec3(cloud.points[i] + v * (times.front() - cloud.stamp_s)) : cloud.points[i];
    const Vec3 last = moving ? Vec3(cloud.points[i] + v * (times.back() - cloud.stamp_s)) : cloud.points[i];
    if (outside(first, last)) continue;
    if (!moving) {
      out.push_back(cloud.points[i]);
    } else {
      for (double t : times) out.push_back(cloud.points[i] + v * (t - cloud.stamp_s));
    }
  }
  return out;
}

// ---- The checks. ----

// Random polytopes of several shapes: the unit-box ones of test_util, scaled, stretched, shifted
// far from the origin, with unnormalised and degenerate (zero) rows.
HPolytope Scene(Rng& rng, int k) {
  HPolytope p = test::RandomPolytope(rng, 2 + k % 25);
  const Vec3 stretch(rng.uniform(0.05, 20.0), rng.uniform(0.05, 20.0), rng.uniform(0.05, 20.0));
  const Vec3 shift = (k % 3 == 0 ? 1e3 : 10.0) * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  HPolytope out;
  out.A = p.A * stretch.cwiseInverse().asDiagonal();  // image under x -> diag(stretch) x + shift
  out.b = p.b + out.A * shift;
  for (int i = 0; i < out.num_faces(); ++i) {
    const double scale = rng.uniform(0.01, 100.0);
    out.A.row(i) *= scale;
    out.b(i) *= scale;
  }
  if (k % 7 == 0) out.add_halfspace(Vec3::Zero(), 1.0);  // dropped by normalized()
  return out;
}

TEST(FormerCode, FromAabbAndNormalizedAreBitIdentical) {
  Rng rng(11);
  for (int k = 0; k < 300; ++k) {
    const Aabb box{Vec3(rng.uniform(-50, 0), rng.uniform(-50, 0), rng.uniform(-50, 0)),
                   Vec3(rng.uniform(0, 50), rng.uniform(0, 50), rng.uniform(0, 50))};
    const HPolytope a = HPolytope::FromAabb(box), b = FormerFromAabb(box);
    ASSERT_TRUE(SameBits(a.A, b.A) && SameBits(a.b, b.b)) << "box " << k;
    HPolytope p = Scene(rng, k);
    p.t_begin_s = 1.0 * k;
    p.t_end_s = 2.0 * k;
    const HPolytope n = p.normalized(), m = FormerNormalized(p);
    ASSERT_TRUE(SameBits(n.A, m.A) && SameBits(n.b, m.b)) << "scene " << k;
    EXPECT_EQ(n.t_begin_s, m.t_begin_s);
    EXPECT_EQ(n.t_end_s, m.t_end_s);
  }
}

TEST(FormerCode, MvieIsBitIdentical) {
  Rng rng(12);
  int solved = 0;
  for (int k = 0; k < 400; ++k) {
    const HPolytope p = Scene(rng, k);
    MvieOptions options;
    if (k % 5 == 0) options.max_outer_iterations = 3;  // iteration limit
    const MvieResult a = MaxVolumeInscribedEllipsoid(p, options);
    const MvieResult b = FormerMvie(p, options);
    ASSERT_EQ(a.status, b.status) << "scene " << k;
    ASSERT_EQ(a.iterations, b.iterations) << "scene " << k;
    ASSERT_TRUE(SameBits(a.ellipsoid.center, b.ellipsoid.center)) << "scene " << k;
    ASSERT_TRUE(SameBits(a.ellipsoid.L, b.ellipsoid.L)) << "scene " << k;
    solved += a.status == MvieStatus::kSuccess ? 1 : 0;
  }
  EXPECT_GT(solved, 250);  // most scenes exercise the full solve
}

TEST(FormerCode, ChebyshevCentreIsBitIdentical) {
  Rng rng(14);
  int solved = 0;
  for (int k = 0; k < 400; ++k) {
    HPolytope p = Scene(rng, k);
    if (k % 11 == 0) p.add_halfspace(Vec3(0.0, 0.0, -1.0), -1e4);  // far beyond: empty
    MvieOptions options;
    options.gap_tolerance = k % 2 == 0 ? 1e-9 : 1e-3;
    if (k % 5 == 0) options.max_outer_iterations = 3;
    const ChebyshevResult a = ChebyshevCenter(p, options);
    const ChebyshevResult b = FormerChebyshev(p, options);
    ASSERT_EQ(a.status, b.status) << "scene " << k;
    ASSERT_TRUE(SameBits(a.center, b.center)) << "scene " << k;
    ASSERT_TRUE(SameBits(a.radius_m, b.radius_m)) << "scene " << k;
    solved += a.status == MvieStatus::kSuccess ? 1 : 0;
  }
  EXPECT_GT(solved, 250);
}

TEST(FormerCode, WindowObstaclePointsWithABoxAreBitIdentical) {
  Rng rng(13);
  for (int k = 0; k < 200; ++k) {
    PointCloud cloud;
    cloud.stamp_s = rng.uniform(-1.0, 1.0);
    const int n = 50 + k;
    for (int i = 0; i < n; ++i) {
      const Vec3 p(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-5, 5));
      Vec3 v = Vec3::Zero();
      const double kind = rng.uniform();
      if (kind < 0.5) v = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-1, 1));
      if (kind > 0.95) v = Vec3(0.0, 1e-170, 0.0);  // squares underflow: static
      cloud.push_back(p, v);
    }
    if (k % 4 == 0) cloud.points[static_cast<std::size_t>(k % n)].x() = std::numeric_limits<double>::infinity();
    if (k % 4 == 1) cloud.velocities[static_cast<std::size_t>(k % n)].y() = std::numeric_limits<double>::quiet_NaN();
    if (k % 4 == 2) cloud.velocities.resize(static_cast<std::size_t>(n / 2));  // the rest: static
    const Vec3 c(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-2, 2));
    const Vec3 half(rng.uniform(0.5, 6), rng.uniform(0.5, 6), rng.uniform(0.5, 3));
    const Aabb box{c - half, c + half};
    const double t0 = rng.uniform(0.0, 3.0), t1 = t0 + rng.uniform(0.05, 2.5);
    const double dt = k % 9 == 0 ? 0.0 : 0.2;
    const std::vector<Vec3> a = WindowObstaclePoints(cloud, t0, t1, dt, box, 0.5);
    const std::vector<Vec3> b = FormerWindowPoints(cloud, t0, t1, dt, box, 0.5);
    ASSERT_EQ(a.size(), b.size()) << "cloud " << k;
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(SameBits(a[i], b[i])) << "cloud " << k << " point " << i;
  }
}

// BuildPolytope's point filter now tests finiteness only for the points outside the box: the
// first offending point in input order must still decide the status, whether it is non-finite
// (any coordinate, NaN or an infinity of either sign) or within the radius of the seed segment.
TEST(FormerCode, BuildPolytopeReportsTheFirstBadPointInInputOrder) {
  const Vec3 a(0, 0, 0), b(2, 0, 0);
  CorridorOptions options;
  const Aabb box = SeedBox(a, b, options);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Vec3 on_seed(1.0, 0.1, 0.0);
  const Vec3 far_ok(1.0, 2.5, 0.0);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double bad : {nan, inf, -inf}) {
      Vec3 q(1.0, 0.0, 0.0);  // on the seed but for the bad coordinate
      q[axis] = bad;
      const std::vector<Vec3> bad_first = {far_ok, q, on_seed};
      const std::vector<Vec3> seed_first = {far_ok, on_seed, q};
      EXPECT_EQ(BuildPolytope(a, b, bad_first, box, options).status, CorridorStatus::kInvalidInput);
      EXPECT_EQ(BuildPolytope(a, b, seed_first, box, options).status, CorridorStatus::kSeedInCollision);
      const std::vector<Vec3> only_bad = {far_ok, q};
      EXPECT_EQ(BuildPolytope(a, b, only_bad, box, options).status, CorridorStatus::kInvalidInput);
    }
  }
  EXPECT_EQ(BuildPolytope(a, b, {far_ok}, box, options).status, CorridorStatus::kSuccess);
}

}  // namespace
}  // namespace spot
