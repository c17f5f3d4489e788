// ST-RRT*'s sampling in space (internal header of spot::st_rrt): a uniform point of a box, and of
// the informed set within the bounds.
//
// The informed set (paper eq. (3), Gammell et al. 2014) is the prolate spheroid with foci at the
// root and the goal and major axis c_best (cost units, about twice their distance at the paper's
// weights), so it reaches far above and beside the arena. A uniform point of its part within the
// bounds is drawn by rejection from the spheroid's bounding box clipped to the bounds: uniform in
// that box and kept when inside the spheroid is uniform on the intersection. Before (until
// 2026-12-23), unit-ball draws (by rejection from a cube) were scaled and rotated into the
// spheroid and redrawn up to 8 times until one fell in the bounds, else the whole bounds were
// sampled: uniform on the intersection too when a draw was kept, but most of the spheroid lies
// outside the arena (about 12 000 draws for the 2 000 samples of an Initial call). In the paper's
// arena the clipped box is nearly the bounds and nearly all of it lies in the spheroid: over the 59
// calls of BM_Replay/spot, 10 253 of 10 314 draws were kept. Measured on its Initial call:
// sample() 2.77 -> 0.74 M instructions (callgrind).
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "spot/core/rng.hpp"
#include "spot/core/types.hpp"

namespace spot {
namespace st_rrt_detail {

// Uniform point in the box [lo, hi]. One draw per statement (argument order is unspecified);
// z, y, x is the order GCC gave the committed results.
inline Vec3 InBox(Rng& rng, const Vec3& lo, const Vec3& hi) {
  const double z = rng.uniform(lo.z(), hi.z());
  const double y = rng.uniform(lo.y(), hi.y());
  const double x = rng.uniform(lo.x(), hi.x());
  return Vec3(x, y, z);
}

// The spheroid's frame for foci a and b: centre, focal distance d and the rotation taking x to
// the foci's axis (the identity for coincident foci).
struct SpheroidFrame {
  Vec3 a = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3 b = a;
  double d = 0.0;
  Vec3 centre = Vec3::Zero();
  Mat3 rot = Mat3::Identity();
  SpheroidFrame() = default;
  SpheroidFrame(const Vec3& a_in, const Vec3& b_in) : a(a_in), b(b_in), d((b_in - a_in).norm()), centre(0.5 * (a_in + b_in)) {
    if (d > 1e-12) rot = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), (b - a) / d).toRotationMatrix();
  }
};

// True when p is inside the spheroid of frame f with semi-axes r1 (along the foci) and r2.
inline bool InSpheroid(const SpheroidFrame& f, double r1, double r2, const Vec3& p) {
  const Vec3 local = f.rot.transpose() * (p - f.centre);
  const Vec3 inv_axes2(1.0 / (r1 * r1), 1.0 / (r2 * r2), 1.0 / (r2 * r2));
  return local.cwiseAbs2().dot(inv_axes2) <= 1.0;
}

// A uniform point of the spheroid of frame f (semi-axes r1 along the foci, r2 across) within bb, in
// at most max_draws draws; false when none was kept, when the spheroid is flat or not finite, or
// when its box misses bb.
inline bool InformedSample(Rng& rng, const SpheroidFrame& f, double r1, double r2, const Aabb& bb, int max_draws,
                           Vec3* out) {
  if (!(r1 > 0.0 && r2 > 0.0) || !std::isfinite(r1) || !std::isfinite(r2)) return false;
  const Vec3 axes(r1, r2, r2);
  Vec3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    const double half = f.rot.row(k).cwiseProduct(axes.transpose()).norm();
    lo[k] = std::max(f.centre[k] - half, bb.lo[k]);
    hi[k] = std::min(f.centre[k] + half, bb.hi[k]);
    if (!(lo[k] <= hi[k])) return false;
  }
  for (int k = 0; k < max_draws; ++k) {
    const Vec3 s = InBox(rng, lo, hi);
    if (InSpheroid(f, r1, r2, s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

}  // namespace st_rrt_detail
}  // namespace spot
