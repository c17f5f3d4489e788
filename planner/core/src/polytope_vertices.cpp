// Vertex enumeration by walking the vertex-edge graph (the adjacency method behind reverse search):
// from one vertex, every pair of active planes whose intersection line is a feasible direction
// spans an edge; a ratio test along it finds the neighbour. Degenerate vertices simply have more
// active planes (and more candidate pairs). The walk starts from the centre of the largest inscribed
// ball, found by a small exact LP (an active-set simplex in the four unknowns (x, r)): that LP used to
// be an interior-point solve and two thirds of an enumeration.
#include "spot/core/polytope_vertices.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spot {
namespace {

// Faces as unit normals and offsets, one array per coordinate: the loops over every face below
// (slacks, ratio tests) then run two faces per SIMD instruction.
struct Faces {
  std::vector<double> nx, ny, nz, d;
  int size() const { return static_cast<int>(d.size()); }
  Vec3 n(int i) const { return Vec3(nx[i], ny[i], nz[i]); }
  double slack(int i, const Vec3& x) const { return d[i] - (nx[i] * x.x() + ny[i] * x.y() + nz[i] * x.z()); }
};

Faces ToFaces(const HPolytope& clean) {
  Faces f;
  const int m = clean.num_faces();
  f.nx.resize(m);
  f.ny.resize(m);
  f.nz.resize(m);
  f.d.resize(m);
  for (int i = 0; i < m; ++i) {
    f.nx[i] = clean.A(i, 0);
    f.ny[i] = clean.A(i, 1);
    f.nz[i] = clean.A(i, 2);
    f.d[i] = clean.b(i);
  }
  return f;
}

// Append x unless a vertex within tol exists.
bool AddUnique(std::vector<Vec3>* verts, const Vec3& x, double tol) {
  for (const Vec3& v : *verts)
    if ((v - x).squaredNorm() <= tol * tol) return false;
  verts->push_back(x);
  return true;
}

void SortLex(std::vector<Vec3>* verts) {
  std::sort(verts->begin(), verts->end(), [](const Vec3& a, const Vec3& b) {
    if (a.x() != b.x()) return a.x() < b.x();
    if (a.y() != b.y()) return a.y() < b.y();
    return a.z() < b.z();
  });
}

// Smallest step along d to a face with n.d > eps, from the faces' slacks at the start point (the
// slacks of faces to skip set to +inf); -1 when none. Two passes: the steps (vectorised), then the
// first smallest one.
int RatioTest(const Faces& f, const std::vector<double>& slack, const Vec3& d, std::vector<double>* scratch,
              double* step) {
  const int m = f.size();
  double* __restrict r = scratch->data();
  const double* __restrict nx = f.nx.data();
  const double* __restrict ny = f.ny.data();
  const double* __restrict nz = f.nz.data();
  const double* __restrict sl = slack.data();
  const double dx = d.x(), dy = d.y(), dz = d.z();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) {
    const double nd = nx[i] * dx + ny[i] * dy + nz[i] * dz;
    const double q = std::max(0.0, sl[i]) / nd;  // unconditional, so the loop vectorises
    r[i] = nd > 1e-12 ? q : kInf;
  }
  int best = -1;
  double best_step = kInf;
  for (int i = 0; i < m; ++i) {
    if (r[i] < best_step) {
      best_step = r[i];
      best = i;
    }
  }
  *step = best_step;
  return best;
}

using Vec4 = Eigen::Vector4d;

// Face i as the row (n_i, 1) of the ball problem's constraints n_i.x + r <= d_i.
inline Vec4 BallRow(const Faces& f, int i) { return Vec4(f.nx[i], f.ny[i], f.nz[i], 1.0); }

// Ratio test of the ball problem along dir from z over the constraints not kept active (those in
// the working set except `leaving`, -1 for none); -1 when none limits the step (unbounded).
int BallRatioTest(const Faces& f, const Vec4& z, const Vec4& dir, const std::vector<char>& in_work,
                  int leaving, double* step) {
  int enter = -1;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < f.size(); ++i) {
    if (in_work[i] && i != leaving) continue;
    const double nd = BallRow(f, i).dot(dir);
    if (nd <= 1e-12) continue;
    const double s = std::max(0.0, f.d[i] - BallRow(f, i).dot(z)) / nd;
    if (s < best) {
      best = s;
      enter = i;
    }
  }
  *step = best;
  return enter;
}

// max r s.t. n_i.x + r <= d_i (unit n_i): an active-set (primal simplex) method on z = (x, r).
// z = (x0, min_i d_i - n_i.x0) is feasible for any x0, so there is no phase one. Bland's rule
// (smallest index leaves, smallest index enters on ties) rules out cycling on the many degenerate
// optima (a box's centre has six active faces).
ChebyshevBall SolveBall(const Faces& f) {
  ChebyshevBall out;
  const int m = f.size();
  if (m == 0) return out;
  auto row = [&](int i) { return BallRow(f, i); };
  Vec4 z = Vec4::Zero();
  int first = 0;
  for (int i = 1; i < m; ++i)
    if (f.d[i] < f.d[first]) first = i;
  z(3) = f.d[first];
  std::vector<int> work{first};
  std::vector<char> in_work(m, 0);
  in_work[first] = 1;
  const Vec4 c(0, 0, 0, 1);
  const int max_iter = 100 + 10 * m;
  for (int iter = 0; iter < max_iter; ++iter) {
    const int k = static_cast<int>(work.size());
    Vec4 dir = Vec4::Zero();
    int leave = -1;  // position in `work` of the constraint that becomes inactive
    if (k < 4) {
      // Project c onto the null space of the working rows (Gram-Schmidt, k <= 3).
      Vec4 q[3];
      for (int a = 0; a < k; ++a) {
        Vec4 v = row(work[a]);
        for (int b = 0; b < a; ++b) v -= q[b].dot(v) * q[b];
        q[a] = v.normalized();
      }
      dir = c;
      for (int a = 0; a < k; ++a) dir -= q[a].dot(dir) * q[a];
      if (dir.norm() <= 1e-12) {
        // c is in the row space: multipliers of N^T lambda = c by least squares.
        Eigen::Matrix<double, Eigen::Dynamic, 4, 0, 4, 4> n_w(k, 4);
        for (int a = 0; a < k; ++a) n_w.row(a) = row(work[a]).transpose();
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> lambda =
            (n_w * n_w.transpose()).ldlt().solve(n_w * c);
        for (int a = 0; a < k; ++a)
          if (lambda(a) < -1e-12 && (leave < 0 || work[a] < work[leave])) leave = a;
        if (leave < 0) break;  // optimal
        in_work[work[leave]] = 0;
        work.erase(work.begin() + leave);
        continue;
      }
    } else {
      Eigen::Matrix4d n_w;
      for (int a = 0; a < 4; ++a) n_w.row(a) = row(work[a]).transpose();
      const Eigen::Matrix4d inv = n_w.inverse();
      const Vec4 lambda = inv.transpose() * c;
      for (int a = 0; a < 4; ++a)
        if (lambda(a) < -1e-12 && (leave < 0 || work[a] < work[leave])) leave = a;
      if (leave < 0) break;  // optimal vertex
      dir = -inv.col(leave);
    }
    dir.normalize();
    double best = 0.0;
    const int enter = BallRatioTest(f, z, dir, in_work, leave < 0 ? -1 : work[leave], &best);
    if (enter < 0) return out;  // unbounded radius
    z += best * dir;
    if (leave >= 0) {
      in_work[work[leave]] = 0;
      work.erase(work.begin() + leave);
    }
    if (!in_work[enter]) {
      work.push_back(enter);
      in_work[enter] = 1;
    }
  }
  // The radius is the exact least slack at the centre (not the accumulated r).
  out.center = z.head<3>();
  double r = std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i) r = std::min(r, f.slack(i, out.center));
  out.radius_m = r;
  out.bounded = std::isfinite(r);
  return out;
}

}  // namespace

HPolytope WithoutDuplicateFaces(const HPolytope& in) {
  const int m_in = in.num_faces();
  std::vector<Vec3> unit_a;
  std::vector<double> unit_b;
  unit_a.reserve(m_in);
  unit_b.reserve(m_in);
  for (int i = 0; i < m_in; ++i) {
    const Vec3 a = in.A.row(i).transpose();
    const double n = a.norm();
    if (!(n > 1e-12)) continue;
    unit_a.push_back(a / n);
    unit_b.push_back(in.b(i) / n);
  }
  const int m = static_cast<int>(unit_a.size());
  std::vector<char> dropped(static_cast<std::size_t>(m), 0);
  std::vector<int> kept;
  std::vector<double> offset;
  kept.reserve(m);
  offset.reserve(m);
  for (int i = 0; i < m; ++i) {
    if (dropped[i]) continue;
    double d = unit_b[i];
    for (int j = i + 1; j < m; ++j) {
      // |a_i - a_j|^2 < 1e-24 needs every component within 1e-12: test the first one before the norm.
      if (dropped[j] || std::abs(unit_a[i].x() - unit_a[j].x()) >= 1e-12) continue;
      if ((unit_a[i] - unit_a[j]).squaredNorm() < 1e-24) {
        d = std::min(d, unit_b[j]);
        dropped[j] = 1;
      }
    }
    kept.push_back(i);
    offset.push_back(d);
  }
  HPolytope out;
  out.t_begin_s = in.t_begin_s;
  out.t_end_s = in.t_end_s;
  out.A.resize(static_cast<Eigen::Index>(kept.size()), 3);
  out.b.resize(static_cast<Eigen::Index>(kept.size()));
  for (std::size_t r = 0; r < kept.size(); ++r) {
    out.A.row(static_cast<Eigen::Index>(r)) = unit_a[kept[r]].transpose();
    out.b(static_cast<Eigen::Index>(r)) = offset[r];
  }
  return out;
}

ChebyshevBall LargestInscribedBall(const HPolytope& poly) {
  return SolveBall(ToFaces(WithoutDuplicateFaces(poly)));
}

namespace {

// slack[i] = d_i - n_i.x for every face of f.
inline void SetSlack(const Faces& f, const Vec3& x, std::vector<double>* slack) {
  const int m = f.size();
  double* __restrict out = slack->data();
  const double* __restrict nx = f.nx.data();
  const double* __restrict ny = f.ny.data();
  const double* __restrict nz = f.nz.data();
  const double* __restrict dd = f.d.data();
  for (int i = 0; i < m; ++i) out[i] = dd[i] - (nx[i] * x.x() + ny[i] * x.y() + nz[i] * x.z());
}

// Reach a first vertex from *x (an interior point): a ray to a face, a ray inside that face, a ray
// along the edge. False when a ray is unbounded.
bool ReachFirstVertex(const Faces& f, Vec3* x, std::vector<double>* slack,
                      std::vector<double>* scratch) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Vec3 d(0.2672612419124244, 0.5345224838248488, 0.8017837257372732);
  int chosen[3] = {-1, -1, -1};
  for (int stage = 0; stage < 3; ++stage) {
    if (stage == 1) {
      const Vec3 n0 = f.n(chosen[0]);
      const Vec3 e = std::abs(n0.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      d = (e - e.dot(n0) * n0).normalized();
    } else if (stage == 2) {
      d = f.n(chosen[0]).cross(f.n(chosen[1])).normalized();
    }
    SetSlack(f, *x, slack);
    for (int k = 0; k < stage; ++k) (*slack)[chosen[k]] = kInf;
    double step = 0.0;
    const int hit = RatioTest(f, *slack, d, scratch, &step);
    if (hit < 0) return false;  // unbounded
    *x += step * d;
    chosen[stage] = hit;
  }
  return true;
}

// Every vertex reachable from vertex x along edges into *verts (breadth first). Each pair of planes
// spans at most one edge (a line meets a convex set in one segment), so a pair walked from one end
// is never walked again from the other: every edge costs one ratio test. False when unbounded.
bool WalkEdges(const Faces& f, const Vec3& x, const VertexOptions& options,
               std::vector<double>* slack_io, std::vector<double>* scratch, std::vector<Vec3>* verts) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int m = f.size();
  const double active_tol = options.merge_tol_m;
  std::vector<double>& slack = *slack_io;
  std::vector<char> walked(static_cast<std::size_t>(m) * m, 0);
  std::vector<Vec3> queue;
  std::vector<int> idx;
  idx.reserve(m);
  AddUnique(verts, x, options.merge_tol_m);
  queue.push_back(x);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Vec3 v = queue[head];
    SetSlack(f, v, slack_io);
    idx.clear();
    for (int i = 0; i < m; ++i) {
      if (std::abs(slack[i]) <= active_tol) {
        idx.push_back(i);
        slack[i] = kInf;  // active faces are not hit again
      }
    }
    for (std::size_t a = 0; a < idx.size(); ++a) {
      for (std::size_t b = a + 1; b < idx.size(); ++b) {
        char& done = walked[static_cast<std::size_t>(idx[a]) * m + idx[b]];
        if (done) continue;
        done = 1;
        Vec3 e = f.n(idx[a]).cross(f.n(idx[b]));
        if (e.norm() < 1e-9) continue;
        e.normalize();
        for (double sign : {1.0, -1.0}) {
          const Vec3 dir = sign * e;
          bool feasible = true;
          for (int l : idx) feasible = feasible && f.n(l).dot(dir) <= 1e-9;
          if (!feasible) continue;
          double step = 0.0;
          if (RatioTest(f, slack, dir, scratch, &step) < 0) return false;  // unbounded
          if (step <= options.merge_tol_m) continue;
          const Vec3 w = v + step * dir;
          if (AddUnique(verts, w, options.merge_tol_m)) queue.push_back(w);
        }
      }
    }
    if (verts->size() > 100000) break;  // safety net, never reached on bounded input
  }
  return true;
}

}  // namespace

std::vector<Vec3> EnumerateVertices(const HPolytope& poly_in, const VertexOptions& options) {
  if (!poly_in.A.allFinite() || !poly_in.b.allFinite()) return {};
  const Faces f = ToFaces(WithoutDuplicateFaces(poly_in));
  const int m = f.size();
  if (m < 4) return {};
  const ChebyshevBall ball = SolveBall(f);
  if (!ball.bounded || ball.radius_m < -options.feasibility_tol_m) return {};
  std::vector<double> slack(m), scratch(m);
  Vec3 x = ball.center;
  if (!ReachFirstVertex(f, &x, &slack, &scratch)) return {};
  std::vector<Vec3> verts;
  if (!WalkEdges(f, x, options, &slack, &scratch, &verts)) return {};
  SortLex(&verts);
  return verts;
}

}  // namespace spot
