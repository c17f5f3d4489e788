#include "spot/render/polytope_mesh.hpp"

#include <algorithm>
#include <cmath>

#include "spot/core/polytope_vertices.hpp"

namespace spot::render {

PolytopeMesh BuildPolytopeMesh(const HPolytope& poly_in, const PolytopeMeshOptions& options) {
  PolytopeMesh mesh;
  // NaN compares false with everything, so it would pass the feasibility test: refuse it up front.
  if (!poly_in.A.allFinite() || !poly_in.b.allFinite()) return mesh;
  // Unit normals make the tolerances distances in metres.
  const HPolytope poly = poly_in.normalized();
  const int m = poly.num_faces();
  if (m < 4) return mesh;
  const double tol = options.tolerance_m;

  // The vertices come from the project's one vertex enumeration (spot/core/polytope_vertices.hpp).
  VertexOptions vo;
  vo.feasibility_tol_m = tol;
  vo.merge_tol_m = options.merge_distance_m;
  mesh.vertices = EnumerateVertices(poly, vo);
  if (mesh.vertices.size() < 4) {
    mesh.vertices.clear();
    return mesh;
  }

  // Faces: the vertices on each plane, ordered by angle around their centroid. Coincident planes
  // (duplicate rows) give one face, not two.
  const double on_plane = 10.0 * tol + options.merge_distance_m;
  std::vector<int> kept_faces;
  for (int f = 0; f < m; ++f) {
    const Vec3 n = poly.A.row(f).transpose();
    bool duplicate = false;
    for (int g : kept_faces) {
      if (n.dot(poly.A.row(g).transpose()) > 1.0 - 1e-12 && std::abs(poly.b[f] - poly.b[g]) < on_plane)
        duplicate = true;
    }
    if (duplicate) continue;
    std::vector<Vec3> on;
    for (const Vec3& v : mesh.vertices)
      if (std::abs(n.dot(v) - poly.b[f]) <= on_plane) on.push_back(v);
    if (on.size() < 3) continue;
    Vec3 c = Vec3::Zero();
    for (const Vec3& v : on) c += v;
    c /= static_cast<double>(on.size());
    // (u, w, n) right-handed: increasing angle is counter-clockwise seen from outside (+n).
    const Vec3 u = n.unitOrthogonal();
    const Vec3 w = n.cross(u);
    std::vector<std::pair<double, Vec3>> by_angle;
    by_angle.reserve(on.size());
    for (const Vec3& v : on) by_angle.emplace_back(std::atan2((v - c).dot(w), (v - c).dot(u)), v);
    std::sort(by_angle.begin(), by_angle.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    PolytopeFace face;
    face.normal = n;
    for (const auto& av : by_angle) face.vertices.push_back(av.second);
    // A face of zero area (all points collinear) is an edge: not a face.
    Vec3 area = Vec3::Zero();
    for (std::size_t i = 1; i + 1 < face.vertices.size(); ++i)
      area += (face.vertices[i] - face.vertices[0]).cross(face.vertices[i + 1] - face.vertices[0]);
    if (area.norm() < options.merge_distance_m * options.merge_distance_m) continue;
    mesh.faces.push_back(std::move(face));
    kept_faces.push_back(f);
  }
  if (mesh.faces.size() < 4) {
    mesh.faces.clear();
    mesh.vertices.clear();
  }
  return mesh;
}

double MeshVolume(const PolytopeMesh& mesh) {
  // V = 1/3 sum_f (n_f . x_f) area_f for any point x_f on face f.
  double v = 0.0;
  for (const PolytopeFace& f : mesh.faces) {
    Vec3 area = Vec3::Zero();
    for (std::size_t i = 1; i + 1 < f.vertices.size(); ++i)
      area += (f.vertices[i] - f.vertices[0]).cross(f.vertices[i + 1] - f.vertices[0]);
    v += f.normal.dot(f.vertices[0]) * 0.5 * area.norm();
  }
  return v / 3.0;
}

}  // namespace spot::render
