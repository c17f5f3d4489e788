// A hand-written trace turned into scenes and PNG frames: obstacles where the closed-form
// reflection puts them (checked in the pixels), sensing-range flags, the latest plan, frame times
// and file names, and bad input answered with exit code 2 and a positioned message.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "spot/render/image.hpp"
#include "spot/trace/trace_scene.hpp"

namespace spot::trace {
namespace {

namespace fs = std::filesystem;

// Cylinder 0 starts at x = 15 moving +x at 1 m/s: it reaches the arena edge x = 16 at t = 1 and is
// back at x = 14 at t = 3 (elastic reflection). Cylinder 1 is static and 10 m from the vehicle.
const char* kTrace =
    R"({"type":"header","scenario":"unit","method":"straight","obstacles":2,"trial":0,"seed":1,"arena":{"lo":[0,-8,0],"hi":[16,8,5]},"start":[0,0,1.5],"goal":[16,0,1.5],"vehicle_radius_m":0.3,"vehicle_height_m":0.1,"sensing_range_m":6,"cylinders":[{"center_xy":[15,4],"radius_m":0.7,"height_m":5,"velocity_xy":[1,0]},{"center_xy":[2,-6],"radius_m":0.5,"height_m":5,"velocity_xy":[0,0]}]}
{"type":"state","t":0,"p":[8,2,1.5],"v":[0,0,0],"q":[1,0,0,0],"rpm":[0,0,0,0],"ref":[8,2,1.5]}
{"type":"plan","t":0,"status":"new_trajectory","mode":"incremental","work":1,"message":"","trajectory":{"breaks":[0,4],"coeffs":[[8,1,0, 2,0,0, 1.5,0,0]]},"path":[[8,2,1.5,0],[12,2,1.5,4]],"corridor":[{"A":[[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]],"b":[13,-7,3,-1,2,-1],"t0":0,"t1":4}]}
{"type":"cloud","t":0,"points":[[14.3,4,1]],"dynamic":[1]}
{"type":"state","t":3,"p":[11,2,1.5],"v":[1,0,0],"q":[1,0,0,0],"rpm":[0,0,0,0],"ref":[11,2,1.5]}
{"type":"outcome","outcome":"success"}
)";

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

Trace MustRead(const std::string& text) {
  Trace t;
  TraceError e;
  EXPECT_TRUE(ParseTrace(text, "mem", &t, &e)) << e.to_string();
  return t;
}

TEST(TraceScene, ObstaclesFollowTheClosedFormReflection) {
  const Trace t = MustRead(kTrace);
  const render::Scene s = BuildScene(t, FrameAt(t, 3.0));
  ASSERT_EQ(s.cylinders.size(), 2u);
  EXPECT_NEAR(s.cylinders[0].center_xy.x(), 14.0, 1e-12);  // 15 + 3, reflected at 16
  EXPECT_NEAR(s.cylinders[0].center_xy.y(), 4.0, 1e-12);
  // Vehicle at (11, 2): cylinder 0 is 3.6 - 0.7 m away (sensed), cylinder 1 ~12 m (not).
  EXPECT_TRUE(s.cylinders[0].in_sensing_range);
  EXPECT_FALSE(s.cylinders[1].in_sensing_range);
  ASSERT_TRUE(s.vehicle.has_value());
  EXPECT_EQ(s.vehicle->p, Vec3(11, 2, 1.5));
  EXPECT_EQ(s.trajectory.num_pieces(), 1);
  EXPECT_EQ(s.corridor.size(), 1u);
  EXPECT_EQ(s.path.size(), 2u);
  EXPECT_EQ(s.cloud_points.size(), 1u);
  EXPECT_EQ(s.cloud_dynamic[0], 1);
  EXPECT_EQ(s.flown_path.size(), 2u);
  EXPECT_DOUBLE_EQ(s.t_s, 3.0);
}

TEST(TraceScene, RenderedFrameShowsTheObstacleWhereTheTraceSaysItIs) {
  const std::string trace = WriteTemp("spot_trace_scene.jsonl", kTrace);
  const std::string out = ::testing::TempDir() + "/spot_trace_scene_frames";
  fs::remove_all(out);
  RenderFramesRequest req;
  req.trace_path = trace;
  req.at_s = 3.0;
  req.views = {render::View::kTop, render::View::kChase};
  req.out_dir = out;
  req.options.width_px = 320;
  req.options.height_px = 240;
  req.options.shading = false;
  req.options.draw_grid = false;
  std::ostringstream log, err;
  ASSERT_EQ(RenderTraceFrames(req, log, err), 0) << err.str();
  const std::string top = out + "/frame_top_00003.000.png";
  ASSERT_TRUE(fs::exists(top)) << log.str();
  EXPECT_TRUE(fs::exists(out + "/frame_chase_00003.000.png"));
  render::Image img;
  std::string msg;
  ASSERT_TRUE(render::ReadPng(top, &img, &msg)) << msg;
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  // The reflected cylinder's top around (14, 4) has the sensed colour; beside where it started,
  // (15.1, 5.5) is 1.5 m from its centre now, so bare ground; the static one is unsensed.
  const Trace t = MustRead(kTrace);
  const render::Scene s = BuildScene(t, FrameAt(t, 3.0));
  const render::Camera cam = render::MakeCamera(s, render::View::kTop, req.options);
  auto colour_at = [&](const Vec3& p) {
    Vec2 px;
    EXPECT_TRUE(cam.project(p, &px));
    const std::uint8_t* c = img.at(static_cast<int>(px.x()), static_cast<int>(px.y()));
    return std::array<int, 3>{c[0], c[1], c[2]};
  };
  auto near = [](std::array<int, 3> a, const render::Rgba& c) {
    const int r = static_cast<int>(std::lround(c.r * 255)), g = static_cast<int>(std::lround(c.g * 255)),
              b = static_cast<int>(std::lround(c.b * 255));
    return std::abs(a[0] - r) <= 2 && std::abs(a[1] - g) <= 2 && std::abs(a[2] - b) <= 2;
  };
  EXPECT_TRUE(near(colour_at(Vec3(14.2, 4.2, 5)), req.options.cylinder_sensed));
  EXPECT_TRUE(near(colour_at(Vec3(15.1, 5.5, 0)), req.options.ground));
  EXPECT_TRUE(near(colour_at(Vec3(2, -6, 5)), req.options.cylinder_unsensed));
}

TEST(TraceScene, FrameTimesAndNames) {
  RenderFramesRequest req;
  std::vector<double> times;
  std::string err;
  req.every_s = 0.5;
  ASSERT_TRUE(FrameTimes(req, 2.0, &times, &err));
  EXPECT_EQ(times, (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0}));
  req.every_s = 0.1;
  ASSERT_TRUE(FrameTimes(req, 0.3, &times, &err));
  EXPECT_EQ(times.size(), 4u);  // 0.3 / 0.1 is 2.9999999999999996 in doubles; still 4 frames
  req.every_s.reset();
  ASSERT_TRUE(FrameTimes(req, 7.25, &times, &err));
  EXPECT_EQ(times, (std::vector<double>{7.25}));  // neither flag: the last instant
  req.at_s = 1.0;
  req.every_s = 1.0;
  EXPECT_FALSE(FrameTimes(req, 2.0, &times, &err));
  req.every_s.reset();
  req.at_s = -1.0;
  EXPECT_FALSE(FrameTimes(req, 2.0, &times, &err));
  req.at_s.reset();
  req.every_s = 1e-6;
  EXPECT_FALSE(FrameTimes(req, 100.0, &times, &err));
  EXPECT_NE(err.find("limit"), std::string::npos);
  EXPECT_EQ(FrameFileName(render::View::kTop, 12.5), "frame_top_00012.500.png");
  EXPECT_EQ(FrameFileName(render::View::kChase, 0.0), "frame_chase_00000.000.png");
  EXPECT_LT(FrameFileName(render::View::kTop, 9.5), FrameFileName(render::View::kTop, 10.0));
}

TEST(TraceScene, BadInputExitsTwoWithAPositionedMessageAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "/spot_trace_scene_bad";
  fs::remove_all(out);
  RenderFramesRequest req;
  req.out_dir = out;
  std::ostringstream log, err;

  req.trace_path = ::testing::TempDir() + "/does-not-exist.jsonl";
  EXPECT_EQ(RenderTraceFrames(req, log, err), 2);
  EXPECT_EQ(err.str().rfind("spotsim: error: ", 0), 0u) << err.str();

  std::string bad = kTrace;
  bad.replace(bad.find("\"p\":[11,2,1.5]"), 14, "\"p\":[11,2,]");
  req.trace_path = WriteTemp("spot_trace_scene_bad.jsonl", bad);
  err.str("");
  EXPECT_EQ(RenderTraceFrames(req, log, err), 2);
  EXPECT_NE(err.str().find("spot_trace_scene_bad.jsonl:5:"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find(": error: "), std::string::npos);

  req.trace_path = WriteTemp("spot_trace_scene_ok.jsonl", kTrace);
  req.at_s = 1.0;
  req.every_s = 2.0;
  err.str("");
  EXPECT_EQ(RenderTraceFrames(req, log, err), 2);
  EXPECT_NE(err.str().find("--at"), std::string::npos);
  req.every_s.reset();
  req.options.width_px = 0;
  EXPECT_EQ(RenderTraceFrames(req, log, err), 2);
  EXPECT_FALSE(fs::exists(out));  // nothing written for bad input
}

TEST(TraceScene, EveryWritesOneFramePerStepAndView) {
  const std::string out = ::testing::TempDir() + "/spot_trace_scene_every";
  fs::remove_all(out);
  RenderFramesRequest req;
  req.trace_path = WriteTemp("spot_trace_scene_every.jsonl", kTrace);
  req.every_s = 1.5;  // 0, 1.5, 3.0
  req.views = {render::View::kTop, render::View::kChase};
  req.out_dir = out;
  req.options.width_px = 96;
  req.options.height_px = 64;
  std::ostringstream log, err;
  ASSERT_EQ(RenderTraceFrames(req, log, err), 0) << err.str();
  int n = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 6);
  EXPECT_TRUE(fs::exists(out + "/frame_chase_00001.500.png"));
}

}  // namespace
}  // namespace spot::trace
