// Fixed-function GL drawing of a Scene. Legacy GL keeps this short and runs on any Mesa (OSMesa's
// software rasteriser or, later, an EGL surfaceless context); shading is computed here per vertex
// so colours are predictable (tests check them) and no GL lighting state is involved.
#include "spot/render/renderer.hpp"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>

#include "spot/render/polytope_mesh.hpp"

namespace spot::render {

const char* to_string(RenderStatus s) {
  switch (s) {
    case RenderStatus::kOk: return "ok";
    case RenderStatus::kBadOptions: return "bad_options";
    case RenderStatus::kContextError: return "context_error";
  }
  return "unknown";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix4d LookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized();
  Vec3 s = f.cross(up);
  if (s.norm() < 1e-9) s = f.unitOrthogonal();
  s.normalize();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d Ortho(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 / (r - l);
  m(1, 1) = 2.0 / (t - b);
  m(2, 2) = -2.0 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  m(3, 3) = 1.0;
  return m;
}

Eigen::Matrix4d Perspective(double fovy_rad, double aspect, double n, double f) {
  const double c = 1.0 / std::tan(0.5 * fovy_rad);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = c / aspect;
  m(1, 1) = c;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2.0 * f * n / (n - f);
  m(3, 2) = -1.0;
  return m;
}

// Highest thing in the scene, so the top camera sits above all of it.
double SceneTop(const Scene& scene) {
  double top = std::max(scene.arena.hi.z(), 1.0);
  for (const SceneCylinder& c : scene.cylinders) top = std::max(top, c.height_m);
  if (scene.vehicle) top = std::max(top, scene.vehicle->p.z());
  return top;
}

// The direction the chase camera looks along (horizontal unit vector).
Vec3 ChaseDirection(const Scene& scene) {
  const SceneVehicle& v = *scene.vehicle;
  Vec3 d(v.v.x(), v.v.y(), 0.0);
  if (d.norm() > 0.2) return d.normalized();
  d = v.q * Vec3::UnitX();
  d.z() = 0.0;
  if (d.norm() > 1e-3) return d.normalized();
  if (scene.goal) {
    d = *scene.goal - v.p;
    d.z() = 0.0;
    if (d.norm() > 1e-3) return d.normalized();
  }
  return Vec3::UnitX();
}

}  // namespace

bool Camera::project(const Vec3& p_world, Vec2* pixel) const {
  const Eigen::Vector4d clip = projection * view * p_world.homogeneous();
  if (!(clip.w() > 0.0)) return false;
  const Vec3 ndc = clip.head<3>() / clip.w();
  if (ndc.z() < -1.0 || ndc.z() > 1.0) return false;
  pixel->x() = 0.5 * (ndc.x() + 1.0) * width_px;
  pixel->y() = 0.5 * (1.0 - ndc.y()) * height_px;
  return true;
}

Camera MakeCamera(const Scene& scene, View view, const RenderOptions& options) {
  Camera cam;
  cam.width_px = options.width_px;
  cam.height_px = options.height_px;
  const double aspect = static_cast<double>(std::max(options.width_px, 1)) / std::max(options.height_px, 1);
  const Vec3 centre(0.5 * (scene.arena.lo.x() + scene.arena.hi.x()),
                    0.5 * (scene.arena.lo.y() + scene.arena.hi.y()), 0.0);
  if (view == View::kTop) {
    double hx = 0.5 * (scene.arena.hi.x() - scene.arena.lo.x()) + options.top_margin_m;
    double hy = 0.5 * (scene.arena.hi.y() - scene.arena.lo.y()) + options.top_margin_m;
    hx = std::max(hx, 0.5);
    hy = std::max(hy, 0.5);
    // Keep metres square: widen whichever side is short for the image's aspect.
    if (hx / hy < aspect) hx = hy * aspect;
    else hy = hx / aspect;
    const double z_eye = SceneTop(scene) + 5.0;
    cam.eye = centre + Vec3(0, 0, z_eye);
    cam.view = LookAt(cam.eye, centre, Vec3::UnitY());
    cam.projection = Ortho(-hx, hx, -hy, hy, 0.1, z_eye + 5.0);
    cam.orthographic = true;
  } else {
    Vec3 target = centre + Vec3(0, 0, 1.0);
    Vec3 dir = Vec3::UnitX();
    if (scene.vehicle) {
      dir = ChaseDirection(scene);
      target = scene.vehicle->p;
    }
    cam.eye = target - options.chase_distance_m * dir + Vec3(0, 0, options.chase_height_m);
    const Vec3 look_at = target + 2.0 * dir;
    cam.view = LookAt(cam.eye, look_at, Vec3::UnitZ());
    cam.projection = Perspective(options.chase_fov_deg * kPi / 180.0, aspect, 0.1, 300.0);
    cam.orthographic = false;
  }
  return cam;
}

namespace {

// Draws one scene into the current GL context.
class Painter {
 public:
  Painter(const Scene& scene, const RenderOptions& options)
      : scene_(scene), opt_(options), light_(options.light_dir.normalized()) {
    if (!light_.allFinite()) light_ = Vec3::UnitZ();
  }

  void draw(const Camera& cam) {
    const Rgba& bg = opt_.background;
    glClearColor(bg.r, bg.g, bg.b, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_LIGHTING);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glShadeModel(GL_SMOOTH);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_BLEND);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(cam.projection.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(cam.view.data());

    ground();
    for (const SceneCylinder& c : scene_.cylinders) cylinder(c);
    if (scene_.start) marker(*scene_.start, opt_.start_marker);
    if (scene_.goal) marker(*scene_.goal, opt_.goal_marker);
    if (scene_.vehicle) vehicle(*scene_.vehicle);
    if (opt_.draw_tree) tree();
    if (opt_.draw_cloud) cloud();
    if (opt_.draw_tracked) tracked();
    polyline(scene_.flown_path, opt_.flown_path, opt_.line_width_px);
    if (opt_.draw_path) path();
    trajectory();
    // Translucent last, over everything opaque, without writing depth (one colour and alpha for
    // every face, so the blend does not depend on the drawing order).
    if (opt_.draw_corridor) corridor();
  }

 private:
  float px(float w) const { return w * static_cast<float>(opt_.supersample); }

  double shade(const Vec3& n) const {
    if (!opt_.shading) return 1.0;
    return opt_.ambient + (1.0 - opt_.ambient) * 0.5 * (1.0 + n.dot(light_));
  }

  static void color(const Rgba& c, double k = 1.0) {
    const float f = static_cast<float>(k);
    glColor4f(std::min(1.0f, c.r * f), std::min(1.0f, c.g * f), std::min(1.0f, c.b * f), c.a);
  }

  static void vertex(const Vec3& p) { glVertex3d(p.x(), p.y(), p.z()); }

  void ground() {
    const double m = opt_.ground_margin_m;
    const Aabb& a = scene_.arena;
    const double x0 = a.lo.x() - m, x1 = a.hi.x() + m, y0 = a.lo.y() - m, y1 = a.hi.y() + m;
    // The ground is pushed back in depth so lines and points lying on it win the depth test.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
    color(opt_.ground, shade(Vec3::UnitZ()));
    glBegin(GL_QUADS);
    glVertex3d(x0, y0, 0.0);
    glVertex3d(x1, y0, 0.0);
    glVertex3d(x1, y1, 0.0);
    glVertex3d(x0, y1, 0.0);
    glEnd();
    glDisable(GL_POLYGON_OFFSET_FILL);
    if (opt_.draw_grid && opt_.grid_spacing_m > 0.0) {
      const double s = opt_.grid_spacing_m;
      glLineWidth(px(opt_.thin_line_width_px));
      color(opt_.grid);
      glBegin(GL_LINES);
      for (double x = std::ceil(x0 / s) * s; x <= x1; x += s) {
        glVertex3d(x, y0, 0.0);
        glVertex3d(x, y1, 0.0);
      }
      for (double y = std::ceil(y0 / s) * s; y <= y1; y += s) {
        glVertex3d(x0, y, 0.0);
        glVertex3d(x1, y, 0.0);
      }
      glEnd();
    }
    glLineWidth(px(opt_.line_width_px));
    color(opt_.arena_outline);
    glBegin(GL_LINE_LOOP);
    glVertex3d(a.lo.x(), a.lo.y(), 0.0);
    glVertex3d(a.hi.x(), a.lo.y(), 0.0);
    glVertex3d(a.hi.x(), a.hi.y(), 0.0);
    glVertex3d(a.lo.x(), a.hi.y(), 0.0);
    glEnd();
  }

  void cylinder(const SceneCylinder& c) {
    const Rgba& base = c.in_sensing_range ? opt_.cylinder_sensed : opt_.cylinder_unsensed;
    const int n = std::max(opt_.cylinder_segments, 3);
    const double r = c.radius_m, h = c.height_m;
    glBegin(GL_QUAD_STRIP);
    for (int i = 0; i <= n; ++i) {
      const double a = 2.0 * kPi * i / n;
      const Vec3 nrm(std::cos(a), std::sin(a), 0.0);
      color(base, shade(nrm));
      glVertex3d(c.center_xy.x() + r * nrm.x(), c.center_xy.y() + r * nrm.y(), 0.0);
      glVertex3d(c.center_xy.x() + r * nrm.x(), c.center_xy.y() + r * nrm.y(), h);
    }
    glEnd();
    color(base, shade(Vec3::UnitZ()));
    glBegin(GL_TRIANGLE_FAN);
    glVertex3d(c.center_xy.x(), c.center_xy.y(), h);
    for (int i = 0; i <= n; ++i) {
      const double a = 2.0 * kPi * i / n;
      glVertex3d(c.center_xy.x() + r * std::cos(a), c.center_xy.y() + r * std::sin(a), h);
    }
    glEnd();
  }

  void vehicle(const SceneVehicle& v) {
    const Mat3 R = v.q.normalized().toRotationMatrix();
    const int n = std::max(opt_.cylinder_segments, 3);
    const double r = v.radius_m;
    const double hh = 0.5 * std::max(v.height_m, 0.04);
    const Vec3 up = R.col(2);
    auto rim = [&](int i, double z) {
      const double a = 2.0 * kPi * i / n;
      return Vec3(v.p + R * Vec3(r * std::cos(a), r * std::sin(a), z));
    };
    glBegin(GL_QUAD_STRIP);
    for (int i = 0; i <= n; ++i) {
      const double a = 2.0 * kPi * i / n;
      color(opt_.vehicle, shade(R * Vec3(std::cos(a), std::sin(a), 0.0)));
      vertex(rim(i, -hh));
      vertex(rim(i, hh));
    }
    glEnd();
    for (const double side : {1.0, -1.0}) {
      color(opt_.vehicle, shade(side * up));
      glBegin(GL_TRIANGLE_FAN);
      vertex(v.p + side * hh * up);
      for (int i = 0; i <= n; ++i) vertex(rim(i, side * hh));
      glEnd();
    }
    // Nose: the body x axis, on top of the disc.
    glLineWidth(px(1.5f * opt_.line_width_px));
    color(opt_.vehicle_nose);
    glBegin(GL_LINES);
    vertex(v.p + R * Vec3(0, 0, hh + 0.01));
    vertex(v.p + R * Vec3(1.4 * r, 0, hh + 0.01));
    glEnd();
  }

  void marker(const Vec3& p, const Rgba& c) {
    const double s = opt_.marker_size_m;
    // A cube at the point and a pole down to the ground.
    static const int kFaces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                     {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    static const double kNormals[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
                                          {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
    Vec3 corner[8];
    for (int i = 0; i < 8; ++i)
      corner[i] = p + s * Vec3((i & 4) ? 1 : -1, (i & 2) ? 1 : -1, (i & 1) ? 1 : -1);
    glBegin(GL_QUADS);
    for (int f = 0; f < 6; ++f) {
      color(c, shade(Vec3(kNormals[f][0], kNormals[f][1], kNormals[f][2])));
      for (int k = 0; k < 4; ++k) vertex(corner[kFaces[f][k]]);
    }
    glEnd();
    glLineWidth(px(opt_.thin_line_width_px));
    color(c);
    glBegin(GL_LINES);
    vertex(p);
    glVertex3d(p.x(), p.y(), 0.0);
    glEnd();
  }

  void polyline(const std::vector<Vec3>& pts, const Rgba& c, float width_px) {
    if (pts.size() < 2) return;
    glLineWidth(px(width_px));
    color(c);
    glBegin(GL_LINE_STRIP);
    for (const Vec3& p : pts) vertex(p);
    glEnd();
  }

  void trajectory() {
    const PiecewisePolynomial& traj = scene_.trajectory;
    if (traj.empty() || !traj.all_finite() || !(traj.duration() > 0.0)) return;
    const double t_begin = traj.t_begin(), t_end = traj.t_end();
    // The part still ahead of "now"; the whole of it when now lies outside.
    double t0 = std::max(t_begin, scene_.t_s);
    if (t0 >= t_end) t0 = t_begin;
    const double dt = opt_.trajectory_dt_s > 0.0 ? opt_.trajectory_dt_s : 0.05;
    const int steps = std::clamp(static_cast<int>(std::ceil((t_end - t0) / dt)), 1, 20000);
    glLineWidth(px(1.5f * opt_.line_width_px));
    glBegin(GL_LINE_STRIP);
    for (int i = 0; i <= steps; ++i) {
      const double t = t0 + (t_end - t0) * i / steps;
      color(TimeColor((t - t_begin) / (t_end - t_begin)));
      vertex(traj.position(t));
    }
    glEnd();
  }

  void path() {
    if (scene_.path.empty()) return;
    std::vector<Vec3> pts;
    pts.reserve(scene_.path.size());
    for (const PathNode& n : scene_.path) pts.push_back(n.p);
    polyline(pts, opt_.path, opt_.thin_line_width_px);
    glPointSize(px(2.0f * opt_.point_size_px));
    color(opt_.path);
    glBegin(GL_POINTS);
    for (const Vec3& p : pts) vertex(p);
    glEnd();
  }

  void tree() {
    if (scene_.tree_edges.empty()) return;
    glEnable(GL_BLEND);
    glLineWidth(px(opt_.thin_line_width_px));
    color(opt_.tree);
    glBegin(GL_LINES);
    for (const auto& e : scene_.tree_edges) {
      vertex(e.first);
      vertex(e.second);
    }
    glEnd();
    glDisable(GL_BLEND);
  }

  void cloud() {
    if (scene_.cloud_points.empty()) return;
    const bool labelled = scene_.cloud_dynamic.size() == scene_.cloud_points.size();
    glPointSize(px(opt_.point_size_px));
    glBegin(GL_POINTS);
    for (std::size_t i = 0; i < scene_.cloud_points.size(); ++i) {
      color(labelled && scene_.cloud_dynamic[i] ? opt_.cloud_dynamic : opt_.cloud_static);
      vertex(scene_.cloud_points[i]);
    }
    glEnd();
  }

  void tracked() {
    if (scene_.tracked.empty()) return;
    glLineWidth(px(opt_.thin_line_width_px));
    color(opt_.tracked_box);
    glBegin(GL_LINES);
    for (const TrackedObstacle& b : scene_.tracked) {
      const Vec3 h = 0.5 * b.size;
      for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        for (int k = 0; k < 4; ++k) {
          Vec3 a = b.center, e = b.center;
          a[axis] -= h[axis];
          e[axis] += h[axis];
          const double su = (k & 1) ? h[u] : -h[u], sw = (k & 2) ? h[w] : -h[w];
          a[u] += su; e[u] += su;
          a[w] += sw; e[w] += sw;
          vertex(a);
          vertex(e);
        }
      }
    }
    glEnd();
  }

  void corridor() {
    if (scene_.corridor.empty()) return;
    // Clip every polytope to a generous box so an unbounded one still has a boundary to draw.
    const Aabb& a = scene_.arena;
    Aabb clip;
    clip.lo = Vec3(a.lo.x() - 20.0, a.lo.y() - 20.0, std::min(a.lo.z(), 0.0) - 5.0);
    clip.hi = Vec3(a.hi.x() + 20.0, a.hi.y() + 20.0, std::max(a.hi.z(), 1.0) + 20.0);
    const HPolytope box = HPolytope::FromAabb(clip);
    std::vector<PolytopeMesh> meshes;
    meshes.reserve(scene_.corridor.size());
    for (const HPolytope& p : scene_.corridor) {
      HPolytope q = p;
      for (int i = 0; i < box.num_faces(); ++i) q.add_halfspace(box.A.row(i).transpose(), box.b[i]);
      meshes.push_back(BuildPolytopeMesh(q));
    }
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    color(opt_.corridor);
    for (const PolytopeMesh& m : meshes) {
      for (const PolytopeFace& f : m.faces) {
        glBegin(GL_TRIANGLE_FAN);
        for (const Vec3& v : f.vertices) vertex(v);
        glEnd();
      }
    }
    glLineWidth(px(opt_.thin_line_width_px));
    color(opt_.corridor_edges);
    for (const PolytopeMesh& m : meshes) {
      for (const PolytopeFace& f : m.faces) {
        glBegin(GL_LINE_LOOP);
        for (const Vec3& v : f.vertices) vertex(v);
        glEnd();
      }
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }

  const Scene& scene_;
  const RenderOptions& opt_;
  Vec3 light_;
};

}  // namespace

Renderer::Renderer(std::unique_ptr<RenderContext> context) : context_(std::move(context)) {
  if (!context_) context_ = MakeOsMesaContext();
}

Renderer::~Renderer() = default;

RenderStatus Renderer::render(const Scene& scene, View view, const RenderOptions& options, Image* out,
                              std::string* message) {
  *out = Image();
  auto fail = [&](RenderStatus s, const std::string& why) {
    if (message) *message = why;
    return s;
  };
  if (options.width_px < 1 || options.height_px < 1 || options.width_px > 8192 ||
      options.height_px > 8192)
    return fail(RenderStatus::kBadOptions, "image size must be within 1..8192 pixels");
  if (options.supersample < 1 || options.supersample > 4)
    return fail(RenderStatus::kBadOptions, "supersample must be within 1..4");
  const int w = options.width_px * options.supersample;
  const int h = options.height_px * options.supersample;
  std::string error;
  if (context_->width() != w || context_->height() != h) {
    if (!context_->create(w, h, &error)) return fail(RenderStatus::kContextError, error);
  } else if (!context_->make_current()) {
    return fail(RenderStatus::kContextError, "cannot make the GL context current");
  }
  glViewport(0, 0, w, h);
  const Camera cam = MakeCamera(scene, view, options);
  Painter(scene, options).draw(cam);
  Image big;
  if (!context_->read_pixels(&big)) return fail(RenderStatus::kContextError, "cannot read pixels");
  *out = BoxDownsample(big, options.supersample);
  // The frame is opaque whatever blending left in the alpha channel.
  for (std::size_t i = 3; i < out->rgba.size(); i += 4) out->rgba[i] = 255;
  return RenderStatus::kOk;
}

}  // namespace spot::render
