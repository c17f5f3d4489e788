// Rendered pixels checked against where the Camera says things project: cylinder colours at their
// centres, bare ground elsewhere, the corridor's translucent tint exactly inside its footprint,
// trajectory colours by time, supersampled edges, the image size, PNG round trip, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "spot/render/demo_scene.hpp"
#include "spot/render/image.hpp"
#include "spot/render/renderer.hpp"
#include "spot/render/scene.hpp"

namespace spot::render {
namespace {

struct Rgb8 {
  int r, g, b;
};

Rgb8 To8(const Rgba& c) {
  auto q = [](float x) { return static_cast<int>(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f)); };
  return {q(c.r), q(c.g), q(c.b)};
}

Rgb8 Pixel(const Image& img, int x, int y) {
  const std::uint8_t* p = img.at(x, y);
  return {p[0], p[1], p[2]};
}

int Diff(Rgb8 a, Rgb8 b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

// Pixel containing the projection of p (asserts it lands inside the image).
std::pair<int, int> PixelOf(const Camera& cam, const Vec3& p) {
  Vec2 px;
  EXPECT_TRUE(cam.project(p, &px));
  const int x = static_cast<int>(std::floor(px.x())), y = static_cast<int>(std::floor(px.y()));
  EXPECT_TRUE(x >= 0 && y >= 0 && x < cam.width_px && y < cam.height_px) << px.transpose();
  return {std::clamp(x, 0, cam.width_px - 1), std::clamp(y, 0, cam.height_px - 1)};
}

Scene ArenaScene() {
  Scene s;
  s.arena.lo = Vec3(0, -8, 0);
  s.arena.hi = Vec3(16, 8, 5);
  return s;
}

RenderOptions FlatOptions() {
  RenderOptions o;
  o.shading = false;  // exact colours
  o.draw_grid = false;
  return o;
}

Image MustRender(Renderer& r, const Scene& s, View v, const RenderOptions& o) {
  Image img;
  std::string msg;
  EXPECT_EQ(r.render(s, v, o, &img, &msg), RenderStatus::kOk) << msg;
  EXPECT_TRUE(img.valid());
  return img;
}

TEST(Renderer, TopViewCylinderCentresHaveTheirColourAndGroundElsewhere) {
  Scene s = ArenaScene();
  s.cylinders.push_back({Vec2(4, 2), 0.8, 5.0, true});
  s.cylinders.push_back({Vec2(12, -4), 0.5, 5.0, false});
  const RenderOptions o = FlatOptions();
  Renderer r;
  const Image img = MustRender(r, s, View::kTop, o);
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  const Camera cam = MakeCamera(s, View::kTop, o);
  auto [x0, y0] = PixelOf(cam, Vec3(4, 2, 5));
  EXPECT_LE(Diff(Pixel(img, x0, y0), To8(o.cylinder_sensed)), 1);
  auto [x1, y1] = PixelOf(cam, Vec3(12, -4, 5));
  EXPECT_LE(Diff(Pixel(img, x1, y1), To8(o.cylinder_unsensed)), 1);
  // The top view keeps metres square: x grows to the right, y upwards.
  EXPECT_GT(x1, x0);
  EXPECT_GT(y1, y0);
  // Bare ground at a few points away from everything, background outside the ground.
  for (const Vec3& p : {Vec3(8, 6, 0), Vec3(1, -6, 0), Vec3(14, 5, 0)}) {
    auto [x, y] = PixelOf(cam, p);
    EXPECT_LE(Diff(Pixel(img, x, y), To8(o.ground)), 1) << p.transpose();
  }
  EXPECT_LE(Diff(Pixel(img, 0, 0), To8(o.background)), 1);
  // A ring just outside a cylinder's radius is ground again (not a fat blob).
  auto [xg, yg] = PixelOf(cam, Vec3(4 + 0.8 + 0.3, 2, 0));
  EXPECT_LE(Diff(Pixel(img, xg, yg), To8(o.ground)), 1);
}

TEST(Renderer, ShadedTopCapStaysCloseToItsColour) {
  Scene s = ArenaScene();
  s.cylinders.push_back({Vec2(8, 0), 1.0, 5.0, true});
  RenderOptions o;  // defaults: shading and grid on
  Renderer r;
  const Image img = MustRender(r, s, View::kTop, o);
  const Camera cam = MakeCamera(s, View::kTop, o);
  auto [x, y] = PixelOf(cam, Vec3(8.3, 0.3, 5));
  const Vec3 l = o.light_dir.normalized();
  Rgba expected = o.cylinder_sensed;
  const float k = static_cast<float>(o.ambient + (1.0 - o.ambient) * 0.5 * (1.0 + l.z()));
  expected.r *= k;
  expected.g *= k;
  expected.b *= k;
  EXPECT_LE(Diff(Pixel(img, x, y), To8(expected)), 1);
}

TEST(Renderer, CorridorTintsExactlyItsFootprint) {
  Scene s = ArenaScene();
  Aabb b;
  b.lo = Vec3(6, 2, 1);
  b.hi = Vec3(10, 6, 2);
  // A box as an H-polytope, with one extra redundant face.
  HPolytope box = HPolytope::FromAabb(b);
  box.add_halfspace(Vec3(1, 1, 0).normalized(), (Vec3(10, 6, 0)).dot(Vec3(1, 1, 0).normalized()) + 1.0);
  s.corridor.push_back(box);
  RenderOptions o = FlatOptions();
  Renderer r;
  const Image img = MustRender(r, s, View::kTop, o);
  const Camera cam = MakeCamera(s, View::kTop, o);
  // Seen from straight above, the top and bottom faces both lie over each footprint pixel.
  const Rgba g = o.ground, c = o.corridor;
  const float keep = (1.0f - c.a) * (1.0f - c.a);
  const Rgba tinted{g.r * keep + c.r * (1 - keep), g.g * keep + c.g * (1 - keep),
                    g.b * keep + c.b * (1 - keep), 1.0f};
  Vec2 lo_px, hi_px;
  ASSERT_TRUE(cam.project(Vec3(6, 6, 1.5), &lo_px));  // top-left in the image
  ASSERT_TRUE(cam.project(Vec3(10, 2, 1.5), &hi_px));
  int inside = 0, outside = 0;
  const double margin = 3.0;  // the footprint's edges are drawn as lines: keep clear of them
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const bool in = cx > lo_px.x() + margin && cx < hi_px.x() - margin && cy > lo_px.y() + margin &&
                      cy < hi_px.y() - margin;
      if (!in) continue;
      ++inside;
      ASSERT_LE(Diff(Pixel(img, x, y), To8(tinted)), 2) << x << "," << y;
    }
  }
  EXPECT_GT(inside, 1000);
  // Untinted ground on every side of the footprint.
  for (const Vec3& p : {Vec3(5, 4, 0), Vec3(11, 4, 0), Vec3(8, 1, 0), Vec3(8, 7, 0), Vec3(2, -4, 0)}) {
    auto [x, y] = PixelOf(cam, p);
    EXPECT_LE(Diff(Pixel(img, x, y), To8(o.ground)), 1) << p.transpose();
    ++outside;
  }
  EXPECT_EQ(outside, 5);
  // Switching the corridor off removes the tint.
  o.draw_corridor = false;
  const Image plain = MustRender(r, s, View::kTop, o);
  auto [xc, yc] = PixelOf(cam, Vec3(8, 4, 1.5));
  EXPECT_LE(Diff(Pixel(plain, xc, yc), To8(o.ground)), 1);
}

TEST(Renderer, TrajectoryIsColouredByTime) {
  Scene s = ArenaScene();
  State a, b;
  a.t_s = 10.0;
  a.p = Vec3(2, -6, 1.5);
  b.t_s = 20.0;
  b.p = Vec3(14, -6, 1.5);
  s.trajectory = PiecewisePolynomial::QuinticBetween(a, b);
  s.t_s = 0.0;  // before the trajectory: all of it is drawn
  RenderOptions o = FlatOptions();
  Renderer r;
  const Image img = MustRender(r, s, View::kTop, o);
  const Camera cam = MakeCamera(s, View::kTop, o);
  for (const double f : {0.1, 0.5, 0.9}) {
    const double t = 10.0 + 10.0 * f;
    auto [x, y] = PixelOf(cam, s.trajectory.position(t));
    EXPECT_LE(Diff(Pixel(img, x, y), To8(TimeColor(f))), 12) << f;
  }
  // Early and late samples differ visibly.
  auto [xe, ye] = PixelOf(cam, s.trajectory.position(11.0));
  auto [xl, yl] = PixelOf(cam, s.trajectory.position(19.0));
  EXPECT_GT(Diff(Pixel(img, xe, ye), Pixel(img, xl, yl)), 100);
}

TEST(Renderer, ChaseViewSeesTheObstacleAheadAndTheVehicleInTheTopView) {
  Scene s = ArenaScene();
  s.cylinders.push_back({Vec2(8, 0), 0.6, 5.0, true});
  SceneVehicle v;
  v.p = Vec3(3, 0, 1.5);
  v.v = Vec3(1, 0, 0);
  v.radius_m = 0.3;
  s.vehicle = v;
  s.goal = Vec3(16, 0, 1.5);
  RenderOptions o = FlatOptions();
  Renderer r;
  const Image chase = MustRender(r, s, View::kChase, o);
  const Camera cam = MakeCamera(s, View::kChase, o);
  EXPECT_FALSE(cam.orthographic);
  auto [x, y] = PixelOf(cam, Vec3(8 - 0.6, 0, 1.5));  // the face of the cylinder toward the camera
  EXPECT_LE(Diff(Pixel(chase, x, y), To8(o.cylinder_sensed)), 1);
  // The camera is behind the vehicle: the vehicle projects below the image centre, horizontally
  // centred.
  Vec2 pv;
  ASSERT_TRUE(cam.project(v.p, &pv));
  EXPECT_NEAR(pv.x(), 320.0, 1.0);
  EXPECT_GT(pv.y(), 240.0);
  // Behind the camera: not projected.
  EXPECT_FALSE(cam.project(Vec3(-10, 0, 1.5), &pv));

  const Image top = MustRender(r, s, View::kTop, o);
  const Camera tcam = MakeCamera(s, View::kTop, o);
  auto [xv, yv] = PixelOf(tcam, v.p + Vec3(-0.15, 0, 0.05));  // behind the centre, off the nose
  EXPECT_LE(Diff(Pixel(top, xv, yv), To8(o.vehicle)), 1);
}

TEST(Renderer, SupersamplingSoftensEdges) {
  Scene s = ArenaScene();
  s.cylinders.push_back({Vec2(8, 0), 2.0, 5.0, true});
  RenderOptions o = FlatOptions();
  const Rgb8 cyl = To8(o.cylinder_sensed), ground = To8(o.ground);
  auto count_mixed = [&](int ss) {
    o.supersample = ss;
    Renderer r;
    const Image img = MustRender(r, s, View::kTop, o);
    int mixed = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const Rgb8 p = Pixel(img, x, y);
        if (Diff(p, cyl) > 2 && Diff(p, ground) > 2 && Diff(p, To8(o.arena_outline)) > 2 &&
            Diff(p, To8(o.background)) > 2)
          ++mixed;
      }
    return mixed;
  };
  const int hard = count_mixed(1);
  const int soft = count_mixed(2);
  EXPECT_GT(soft, 50);  // a circle of ~60 px radius has hundreds of partly covered edge pixels
  EXPECT_GT(soft, hard);
}

TEST(Renderer, RequestedSizePngRoundTripAndDeterminism) {
  Scene s = ArenaScene();
  s.cylinders.push_back({Vec2(3, 3), 0.5, 5.0, false});
  s.cloud_points = {Vec3(2.5, 3, 1), Vec3(10, -2, 0.5)};
  s.cloud_dynamic = {1, 0};
  s.flown_path = {Vec3(0, 0, 1.5), Vec3(1, 0.2, 1.5), Vec3(2, 0.1, 1.5)};
  s.path = {{Vec3(2, 0, 1.5), 2.0}, {Vec3(6, 1, 1.5), 6.0}};
  s.tree_edges = {{Vec3(2, 0, 1.5), Vec3(4, -1, 1.5)}};
  s.start = Vec3(0, 0, 1.5);
  s.goal = Vec3(16, 0, 1.5);
  RenderOptions o;
  o.width_px = 320;
  o.height_px = 200;
  Renderer r;
  for (const View v : {View::kTop, View::kChase}) {
    const Image a = MustRender(r, s, v, o);
    EXPECT_EQ(a.width, 320);
    EXPECT_EQ(a.height, 200);
    const Image b = MustRender(r, s, v, o);
    EXPECT_EQ(a.rgba, b.rgba) << to_string(v);
    const std::string path = ::testing::TempDir() + "/spot_render_" + to_string(v) + ".png";
    std::string err;
    ASSERT_TRUE(WritePng(path, a, &err)) << err;
    Image back;
    ASSERT_TRUE(ReadPng(path, &back, &err)) << err;
    EXPECT_EQ(back.rgba, a.rgba);
    std::remove(path.c_str());
  }
  // The same renderer switches sizes.
  o.width_px = 64;
  o.height_px = 48;
  EXPECT_EQ(MustRender(r, s, View::kTop, o).width, 64);
}

TEST(Renderer, BadOptionsAreReported) {
  Renderer r;
  Image img;
  std::string msg;
  RenderOptions o;
  o.width_px = 0;
  EXPECT_EQ(r.render(ArenaScene(), View::kTop, o, &img, &msg), RenderStatus::kBadOptions);
  EXPECT_FALSE(msg.empty());
  o.width_px = 10;
  o.supersample = 9;
  EXPECT_EQ(r.render(ArenaScene(), View::kTop, o, &img, &msg), RenderStatus::kBadOptions);
  EXPECT_FALSE(img.valid());
  View v;
  EXPECT_TRUE(ParseView("chase", &v));
  EXPECT_EQ(v, View::kChase);
  EXPECT_FALSE(ParseView("side", &v));
}

TEST(Renderer, EveryCylinderOfTheDemoSceneShowsAtItsCentre) {
  const Scene s = MakeDemoScene(30, 1);
  ASSERT_EQ(s.cylinders.size(), 30u);
  RenderOptions o = FlatOptions();
  o.draw_corridor = false;  // the corridor's tint would change colours under it
  Renderer r;
  const Image img = MustRender(r, s, View::kTop, o);
  const Camera cam = MakeCamera(s, View::kTop, o);
  for (const SceneCylinder& c : s.cylinders) {
    auto [x, y] = PixelOf(cam, Vec3(c.center_xy.x(), c.center_xy.y(), c.height_m));
    const Rgba& want = c.in_sensing_range ? o.cylinder_sensed : o.cylinder_unsensed;
    EXPECT_LE(Diff(Pixel(img, x, y), To8(want)), 1) << c.center_xy.transpose();
  }
}

}  // namespace
}  // namespace spot::render
