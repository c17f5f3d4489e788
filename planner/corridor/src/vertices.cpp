// Vertex enumeration by walking the vertex-edge graph (the adjacency method behind reverse search):
// from one vertex, every pair of active planes whose intersection line is a feasible direction
// spans an edge; a ratio test along it finds the neighbour. Degenerate vertices simply have more
// active planes (and more candidate pairs). Thin (near-flat) polytopes fall back to brute force,
// where the walk's active sets would be ill-conditioned.
#include "spot/corridor/vertices.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "spot/corridor/ellipsoid.hpp"

namespace spot {
namespace {

// Unit rows with near-duplicates merged (the tighter offset kept). The same arithmetic as
// HPolytope::normalized() followed by the pairwise merge, but the rows are written once into
// preallocated storage (growing A row by row was a sixth of a vertex enumeration).
HPolytope CleanFaces(const HPolytope& in) {
  const int m_in = in.num_faces();
  Eigen::Matrix<double, Eigen::Dynamic, 3> unit_a(m_in, 3);
  Eigen::VectorXd unit_b(m_in);
  int m = 0;
  for (int i = 0; i < m_in; ++i) {
    const double n = in.A.row(i).norm();
    if (!(n > 1e-12)) continue;
    unit_a.row(m) = in.A.row(i) / n;
    unit_b(m) = in.b(i) / n;
    ++m;
  }
  std::vector<char> dropped(static_cast<std::size_t>(m), 0);
  std::vector<int> kept;
  std::vector<double> offset;
  kept.reserve(static_cast<std::size_t>(m));
  offset.reserve(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    if (dropped[i]) continue;
    double d = unit_b(i);
    for (int j = i + 1; j < m; ++j) {
      if (!dropped[j] && (unit_a.row(i) - unit_a.row(j)).squaredNorm() < 1e-24) {
        d = std::min(d, unit_b(j));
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
    out.A.row(static_cast<Eigen::Index>(r)) = unit_a.row(kept[r]);
    out.b(static_cast<Eigen::Index>(r)) = offset[r];
  }
  return out;
}

bool Feasible(const HPolytope& poly, const Vec3& x, double tol) {
  return ((poly.A * x - poly.b).array() <= tol).all();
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

// Smallest step along d from x to a face not in `skip` (faces with n.d > eps); -1 when none.
int RatioTest(const HPolytope& poly, const Vec3& x, const Vec3& d, const std::vector<char>& skip, double* step) {
  int best = -1;
  double best_step = std::numeric_limits<double>::infinity();
  for (int i = 0; i < poly.num_faces(); ++i) {
    if (skip[i]) continue;
    const double nd = poly.A.row(i).dot(d);
    if (nd <= 1e-12) continue;
    const double s = std::max(0.0, (poly.b(i) - poly.A.row(i).dot(x)) / nd);
    if (s < best_step) {
      best_step = s;
      best = i;
    }
  }
  *step = best_step;
  return best;
}

}  // namespace

std::vector<Vec3> EnumerateVerticesBruteForce(const HPolytope& poly_in, const VertexOptions& options) {
  const HPolytope poly = CleanFaces(poly_in);
  std::vector<Vec3> verts;
  const int m = poly.num_faces();
  for (int i = 0; i < m; ++i) {
    const Vec3 ni = poly.A.row(i).transpose();
    for (int j = i + 1; j < m; ++j) {
      const Vec3 nj = poly.A.row(j).transpose();
      const Vec3 cij = ni.cross(nj);
      for (int k = j + 1; k < m; ++k) {
        const Vec3 nk = poly.A.row(k).transpose();
        const double det = nk.dot(cij);
        if (std::abs(det) < 1e-10) continue;
        const Vec3 x = (poly.b(i) * nj.cross(nk) + poly.b(j) * nk.cross(ni) + poly.b(k) * cij) / det;
        if (x.allFinite() && Feasible(poly, x, options.feasibility_tol_m))
          AddUnique(&verts, x, options.merge_tol_m);
      }
    }
  }
  SortLex(&verts);
  return verts;
}

std::vector<Vec3> EnumerateVertices(const HPolytope& poly_in, const VertexOptions& options) {
  const HPolytope poly = CleanFaces(poly_in);
  const int m = poly.num_faces();
  if (m < 4) return {};
  MvieOptions cheb_options;
  cheb_options.gap_tolerance = 1e-6;
  const ChebyshevResult cheb = ChebyshevCenter(poly, cheb_options);
  if (cheb.status == MvieStatus::kUnbounded || cheb.status == MvieStatus::kNumericalFailure) return {};
  if (cheb.status == MvieStatus::kEmptyPolytope && cheb.radius_m < -1e-6) return {};
  if (cheb.radius_m < 1e-5) return EnumerateVerticesBruteForce(poly, options);

  const double active_tol = options.merge_tol_m;
  auto active_set = [&](const Vec3& x) {
    std::vector<char> act(m, 0);
    for (int i = 0; i < m; ++i) act[i] = std::abs(poly.A.row(i).dot(x) - poly.b(i)) <= active_tol;
    return act;
  };

  // Reach a first vertex: a ray to a face, a ray inside that face, a ray along the edge.
  Vec3 x = cheb.center;
  std::vector<char> act(m, 0);
  Vec3 d(0.2672612419124244, 0.5345224838248488, 0.8017837257372732);
  std::vector<int> chosen;
  for (int stage = 0; stage < 3; ++stage) {
    if (stage == 1) {
      const Vec3 n0 = poly.A.row(chosen[0]).transpose();
      Vec3 e = std::abs(n0.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      d = (e - e.dot(n0) * n0).normalized();
    } else if (stage == 2) {
      d = poly.A.row(chosen[0]).transpose().cross(poly.A.row(chosen[1]).transpose()).normalized();
    }
    double step = 0.0;
    const int hit = RatioTest(poly, x, d, act, &step);
    if (hit < 0) return {};  // unbounded
    x += step * d;
    act[hit] = 1;
    chosen.push_back(hit);
  }

  std::vector<Vec3> verts;
  std::deque<Vec3> queue;
  AddUnique(&verts, x, options.merge_tol_m);
  queue.push_back(x);
  while (!queue.empty()) {
    const Vec3 v = queue.front();
    queue.pop_front();
    const std::vector<char> s = active_set(v);
    std::vector<int> idx;
    for (int i = 0; i < m; ++i)
      if (s[i]) idx.push_back(i);
    for (size_t a = 0; a < idx.size(); ++a) {
      for (size_t b = a + 1; b < idx.size(); ++b) {
        Vec3 e = poly.A.row(idx[a]).transpose().cross(poly.A.row(idx[b]).transpose());
        if (e.norm() < 1e-9) continue;
        e.normalize();
        for (double sign : {1.0, -1.0}) {
          const Vec3 dir = sign * e;
          bool feasible = true;
          for (int l : idx) feasible = feasible && poly.A.row(l).dot(dir) <= 1e-9;
          if (!feasible) continue;
          double step = 0.0;
          if (RatioTest(poly, v, dir, s, &step) < 0) return {};  // unbounded
          if (step <= options.merge_tol_m) continue;
          const Vec3 w = v + step * dir;
          if (AddUnique(&verts, w, options.merge_tol_m)) queue.push_back(w);
        }
      }
    }
    if (verts.size() > 100000) break;  // safety net, never reached on bounded input
  }
  SortLex(&verts);
  return verts;
}

HPolytope Intersect(const HPolytope& p1, const HPolytope& p2) {
  HPolytope both;
  both.A.resize(p1.num_faces() + p2.num_faces(), 3);
  both.b.resize(p1.num_faces() + p2.num_faces());
  both.A << p1.A, p2.A;
  both.b << p1.b, p2.b;
  both.t_begin_s = std::max(p1.t_begin_s, p2.t_begin_s);
  both.t_end_s = std::min(p1.t_end_s, p2.t_end_s);
  return CleanFaces(both);
}

}  // namespace spot
