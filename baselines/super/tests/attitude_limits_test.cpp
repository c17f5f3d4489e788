// SUPER's attitude test: the flatness map against an independent computation (the Hopf attitude
// built as a rotation matrix and differentiated numerically), and the acceptance test's bounds.
#include "spot/super/attitude_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace spot::super {
namespace {

constexpr double kG = 9.81;

// The attitude with body z along a + g e_z and yaw 0 (the Hopf fibration's section), as a matrix.
Mat3 AttitudeOf(const Vec3& accel) {
  const Vec3 z = (accel + Vec3(0, 0, kG)).normalized();
  const double k = 1.0 / (1.0 + z.z());
  Mat3 r;
  r.col(0) = Vec3(1.0 - z.x() * z.x() * k, -z.x() * z.y() * k, -z.x());
  r.col(1) = Vec3(-z.x() * z.y() * k, 1.0 - z.y() * z.y() * k, -z.y());
  r.col(2) = z;
  return r;
}

TEST(SuperAttitude, BodyRateIsTheRateOfTheHopfAttitudeAndThrustTheNormOfAPlusG) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // A cubic acceleration profile a(t) = a0 + j0 t + s0 t^2 / 2 around t = 0.
    const Vec3 a0(5 * u(rng), 5 * u(rng), 4 * u(rng)), j0(60 * u(rng), 60 * u(rng), 60 * u(rng)),
        s0(300 * u(rng), 300 * u(rng), 300 * u(rng));
    auto accel = [&](double t) { return Vec3(a0 + j0 * t + 0.5 * s0 * t * t); };
    const double h = 1e-6;
    const Mat3 r = AttitudeOf(accel(0.0));
    ASSERT_NEAR((r.transpose() * r - Mat3::Identity()).norm(), 0.0, 1e-12);
    ASSERT_NEAR(r.determinant(), 1.0, 1e-12);
    const Mat3 dr = (AttitudeOf(accel(h)) - AttitudeOf(accel(-h))) / (2 * h);
    const Mat3 w_hat = r.transpose() * dr;  // skew: [w]x in the body frame
    const Vec3 w(w_hat(2, 1), w_hat(0, 2), w_hat(1, 0));
    const AttitudeDemand d = DemandAt(a0, j0);
    EXPECT_NEAR((d.body_rate_radps - w).norm(), 0.0, 1e-5 * (1.0 + w.norm())) << "trial " << trial;
    EXPECT_NEAR(d.thrust_mps2, (a0 + Vec3(0, 0, kG)).norm(), 1e-12);
  }
}

TEST(SuperAttitude, HoverAndConstantAccelerationDemandNoBodyRate) {
  const AttitudeDemand hover = DemandAt(Vec3::Zero(), Vec3::Zero());
  EXPECT_DOUBLE_EQ(hover.thrust_mps2, kG);
  EXPECT_EQ(hover.body_rate_radps, Vec3::Zero());
  const AttitudeDemand pushing = DemandAt(Vec3(3, -2, 1), Vec3::Zero());
  EXPECT_NEAR(pushing.body_rate_radps.norm(), 0.0, 1e-15);
  // Jerk along the thrust changes the thrust's size, not its direction.
  const Vec3 a(2, 1, 0.5);
  const AttitudeDemand along = DemandAt(a, 7.0 * (a + Vec3(0, 0, kG)).normalized());
  EXPECT_NEAR(along.body_rate_radps.norm(), 0.0, 1e-12);
}

// A one-piece trajectory x(t) = c3 t^3 (jerk 6 c3 at all times) from hover: at t = 0 the body rate
// is |6 c3| / g about y, and it is largest there.
PiecewisePolynomial CubicX(double c3, double duration_s) {
  PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 4);
  c(0, 3) = c3;
  c(2, 0) = 1.5;
  return PiecewisePolynomial({0.0, duration_s}, {c});
}

TEST(SuperAttitude, TheTestAcceptsUpToSupersToleranceAndRefusesBeyond) {
  AttitudeLimits limits;  // 2.5 rad/s, thrust 6..20, margin 0.05, a_max 5
  // |w|^2 - 2.5^2 <= 0.05 * 2.5: |w| <= sqrt(6.375) = 2.5249 rad/s.
  const double w_edge = std::sqrt(2.5 * 2.5 + 0.05 * 2.5);
  for (double w : {2.0, 2.5, w_edge - 1e-6, w_edge + 1e-4, 3.0}) {
    const double c3 = w * kG / 6.0;
    // Short enough that the thrust stays inside 6..20 (|a| <= 6 c3 T = w g T).
    const PiecewisePolynomial traj = CubicX(c3, 0.05);
    const AttitudePeaks peaks = SampleAttitude(traj, limits, 15);
    EXPECT_NEAR(peaks.max_body_rate_radps, w, 1e-9) << w;
    EXPECT_LT(peaks.thrust_violation, 0.0);
    EXPECT_EQ(WithinAttitudeLimits(peaks, limits), w <= w_edge) << w;
  }
  // Thrust: (f - 13)^2 - 49 <= 0.05 * 5 accepts f in [13 - sqrt(49.25), 13 + sqrt(49.25)].
  const double f_low = 13.0 - std::sqrt(49.25);
  for (double f : {f_low + 1e-6, f_low - 1e-4}) {
    PiecewisePolynomial::Coeffs c = PiecewisePolynomial::Coeffs::Zero(3, 4);
    c(2, 2) = 0.5 * (f - kG);  // constant vertical acceleration f - g: thrust f, no body rate
    const AttitudePeaks peaks = SampleAttitude(PiecewisePolynomial({0.0, 0.5}, {c}), limits, 12);
    EXPECT_NEAR(peaks.max_body_rate_radps, 0.0, 1e-12);
    EXPECT_EQ(WithinAttitudeLimits(peaks, limits), f >= f_low) << f;
  }
}

}  // namespace
}  // namespace spot::super

namespace spot::super {
namespace {

// The same bits, or both NaN: a NaN's sign and payload depend on which operand of a commutative
// operation the compiler puts first, which no source order fixes (GCC may swap the operands of
// mulpd as of mulsd). They cannot reach a result: a NaN demand is either dropped by the peaks'
// max and the penalties' comparisons or makes the cost NaN, which the L-BFGS objective replaces
// by +inf (CountedObjective).
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

void ExpectSameDemand(const AttitudeDemand& want, const AttitudeDemand& got, const Vec3& a, const Vec3& j) {
  const bool same = SameBits(want.thrust_mps2, got.thrust_mps2) &&
                    SameBits(want.body_rate_radps.x(), got.body_rate_radps.x()) &&
                    SameBits(want.body_rate_radps.y(), got.body_rate_radps.y()) &&
                    SameBits(want.body_rate_radps.z(), got.body_rate_radps.z());
  EXPECT_TRUE(same) << "a = " << a.transpose() << ", j = " << j.transpose() << ": rate "
                    << want.body_rate_radps.transpose() << " vs " << got.body_rate_radps.transpose();
}

// DemandAtPair against DemandAt bit for bit, in both lanes, over random inputs and near-degenerate
// ones: thrust near 0 and at the 1e-9 cut, thrust pointing down (1 + z_z at the 1e-9 clamp), signed
// zeros, tiny, huge, infinite and NaN entries. Every non-NaN entry has the same bits.
TEST(AttitudeLimits, DemandAtPairIsDemandAtBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 15);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  auto entry = [&](double scale) {
    switch (pick(rng)) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return 1e-300 * u(rng);
      case 3: return 1e300 * u(rng);
      case 4: return u(rng) < 0 ? -inf : inf;
      case 5: return nan;
      default: return scale * u(rng);
    }
  };
  std::vector<Vec3> accels, jerks;
  for (int k = 0; k < 20000; ++k) {
    const double scale = std::pow(10.0, 4.0 * u(rng));
    accels.emplace_back(entry(scale), entry(scale), entry(scale));
    jerks.emplace_back(entry(scale), entry(scale), entry(scale));
  }
  // Near-degenerate thrust vectors: a + g e_z at or near 0, pointing straight or almost down.
  for (double dz : {0.0, -0.0, 1e-9, -1e-9, 1e-10, 1.1e-9, 9e-10, -2.0 * kG, -1e3})
    for (double dxy : {0.0, -0.0, 1e-12, 1e-9, 1e-6, 1.0}) {
      accels.emplace_back(dxy, -dxy, -kG + dz);
      jerks.emplace_back(u(rng), u(rng), u(rng));
      accels.emplace_back(dxy, dxy, -kG - 1.0 + dz);
      jerks.emplace_back(0.0, -0.0, u(rng));
    }
  for (std::size_t k = 0; k + 1 < accels.size(); ++k) {
    const Vec3 a[2] = {accels[k], accels[k + 1]}, j[2] = {jerks[k], jerks[k + 1]};
    AttitudeDemand got[2];
    DemandAtPair(a[0], j[0], a[1], j[1], got);
    for (int l = 0; l < 2; ++l) ExpectSameDemand(DemandAt(a[l], j[l]), got[l], a[l], j[l]);
  }
}

}  // namespace
}  // namespace spot::super
