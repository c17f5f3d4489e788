// Penalty functions shared by the MINCO-based optimisers (the corridor optimiser traj_opt.cpp and
// SUPER's backup optimiser): GCOPTER's C1 smoothed L1 and the test that skips a sample's inactive
// faces.
#pragma once

#include "spot/core/types.hpp"

namespace spot {

// C1 smoothed L1: 0 below 0, x - mu/2 above mu, a cubic-quartic blend between. Returns f, sets df.
inline double SmoothedL1(double x, double mu, double* df) {
  if (x <= 0.0) {
    *df = 0.0;
    return 0.0;
  }
  if (x >= mu) {
    *df = 1.0;
    return x - 0.5 * mu;
  }
  const double r = x / mu;
  *df = r * r * (3.0 - 2.0 * r);
  return x * r * r * (1.0 - 0.5 * r);
}

// A point where every face of a polytope (unit normals) was inactive, a.p - b <= 0 as computed,
// and its slack, the smallest -(a.p - b) there (<= 0: no such point yet).
struct InactiveBall {
  Vec3 p = Vec3::Zero();
  double slack = 0.0;
};

// True when every face is certainly inactive at p: p lies within the ball's slack of its point,
// less a margin far above the rounding error of a face value (a face value changes by at most the
// distance moved; face_scale is 1 + max |b| over the faces). A sample deep inside its polytope
// skips its face loop this way, with the penalty it would have computed: zero.
inline bool FacesSurelyInactive(const InactiveBall& ball, double face_scale, const Vec3& p) {
  if (!(ball.slack > 0.0)) return false;
  const double margin = 1e-9 * (face_scale + ball.slack + p.cwiseAbs().sum());
  const double r = ball.slack - margin;
  return r > 0.0 && (p - ball.p).squaredNorm() < r * r;
}

}  // namespace spot
