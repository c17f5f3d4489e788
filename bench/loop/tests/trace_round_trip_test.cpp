// A trace written by TraceWriter and read back by spot::trace's reader gives the same frames, and
// a NaN in a trace is written as null (valid JSON) and read back as NaN.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "spot/core/rng.hpp"
#include "spot/loop/trace_writer.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/trace/trace_reader.hpp"

namespace spot::loop {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/" + name + "_" + std::to_string(::getpid()) + ".jsonl";
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TraceRoundTrip, WrittenStatesAndWorldReadBackAsTheSameFrames) {
  const scenario::LoadResult sc = scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/paper.yaml");
  ASSERT_TRUE(sc.ok());
  bench::TrialConfig c;
  c.scenario = &sc.spec;
  c.method.name = "straight";
  c.obstacles = 30;
  c.trial = 2;
  c.seed = scenario::TrialSeed(1, sc.spec.name, 30, 2);
  c.world = scenario::GenerateWorld(sc.spec, 30, c.seed);
  const std::string path = TempPath("roundtrip");
  TraceWriter w;
  std::string e;
  ASSERT_TRUE(w.open(path, &e)) << e;
  w.header(c, 0.3, 0.1, 6.0);
  Rng rng(9);
  std::vector<sim::RigidBodyState> states;
  for (int i = 0; i < 200; ++i) {
    sim::RigidBodyState s;
    s.t_s = 0.01 * i;
    s.p = Vec3{rng.uniform(0, 16), rng.uniform(-8, 8), rng.uniform(0, 3)};
    s.v = Vec3{rng.normal(), rng.normal(), rng.normal()};
    s.q = Quat(Eigen::AngleAxisd(rng.uniform(-3, 3), Vec3::UnitZ()));
    states.push_back(s);
    w.state(s, s.p + Vec3(0.1, 0, 0));
  }
  w.mode(0.5, PlannerMode::kIdle, PlannerMode::kInitial);
  bench::TrialRecord r;
  r.scenario = "paper";
  r.method = "straight";
  r.path_length_m = 12.5;
  w.outcome(r);
  w = TraceWriter();  // flush and close
  trace::Trace t;
  trace::TraceError te;
  ASSERT_TRUE(trace::ReadTrace(path, &t, &te)) << te.to_string();
  ASSERT_EQ(t.header.cylinders.size(), c.world.cylinders.size());
  for (std::size_t i = 0; i < c.world.cylinders.size(); ++i) {
    EXPECT_NEAR(t.header.cylinders[i].radius_m, c.world.cylinders[i].radius_m, 1e-11);
    EXPECT_NEAR((t.header.cylinders[i].center_xy - c.world.cylinders[i].center_xy).norm(), 0.0, 1e-10);
  }
  ASSERT_EQ(t.states.size(), states.size());
  for (const double at : {0.0, 0.333, 1.0, 1.99, 5.0}) {
    const trace::TraceFrame f = trace::FrameAt(t, at);
    ASSERT_NE(f.state, nullptr);
    // The frame's state is the written state nearest in time (12 significant digits).
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(std::lround(at / 0.01)), states.size() - 1);
    EXPECT_NEAR((f.state->p - states[k].p).norm(), 0.0, 1e-9) << at;
    EXPECT_NEAR((f.state->v - states[k].v).norm(), 0.0, 1e-9) << at;
    EXPECT_NEAR(f.state->q.angularDistance(states[k].q), 0.0, 1e-9) << at;
    EXPECT_EQ(f.flown_path.size(), std::min<std::size_t>(k + 1, states.size())) << at;
    EXPECT_EQ(f.mode, at >= 0.5 ? "initial" : "idle") << at;  // the reader starts in idle
  }
  ::unlink(path.c_str());
}

TEST(TraceRoundTrip, NanIsWrittenAsNullAndReadBackAsNan) {
  const std::string path = TempPath("nan");
  const scenario::LoadResult sc = scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/smoke.yaml");
  ASSERT_TRUE(sc.ok());
  bench::TrialConfig c;
  c.scenario = &sc.spec;
  c.method.name = "straight";
  c.world = scenario::GenerateWorld(sc.spec, 0, 1);
  TraceWriter w;
  std::string e;
  ASSERT_TRUE(w.open(path, &e)) << e;
  w.header(c, 0.3, 0.1, 6.0);
  sim::RigidBodyState s;
  s.t_s = 1.0;
  s.v = Vec3(std::nan(""), 1.0, std::numeric_limits<double>::infinity());
  w.state(s, Vec3::Zero());
  w = TraceWriter();
  const std::string text = ReadAll(path);
  EXPECT_NE(text.find("\"v\":[null,1,null]"), std::string::npos) << text;
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  trace::Trace t;
  trace::TraceError te;
  ASSERT_TRUE(trace::ReadTrace(path, &t, &te)) << te.to_string();
  ASSERT_EQ(t.states.size(), 1u);
  EXPECT_TRUE(std::isnan(t.states[0].v.x()));
  EXPECT_EQ(t.states[0].v.y(), 1.0);
  ::unlink(path.c_str());
}

}  // namespace
}  // namespace spot::loop
