// The process planner: the Python example through the real protocol, every hostile planner an
// error naming its problem with no process left behind, the schema against a real exchange, and
// the codec's pieces against independent oracles (Python's base64, closed-form polynomials).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "spot/process/process_planner.hpp"
#include "spot/process/protocol.hpp"

namespace spot::process {
namespace {

const std::string kSource = SPOT_SOURCE_DIR;
const std::string kHostile = std::string(SPOT_HOSTILE_DIR) + "/hostile.py";

ProcessContext PaperContext() {
  ProcessContext c;
  c.bounds.lo = Vec3(0, -8, 0.8);
  c.bounds.hi = Vec3(16, 8, 3.0);
  return c;
}

PlanRequest Request(double t_s) {
  PlanRequest r;
  r.t_now_s = t_s;
  r.latency_s = 0.05;
  r.measured.t_s = t_s;
  r.measured.p = Vec3(0, 0, 1.5);
  r.start = r.measured;
  r.start.t_s = t_s + r.latency_s;
  r.goal = Vec3(16, 0, 1.5);
  r.bounds = PaperContext().bounds;
  for (int i = 0; i < 50; ++i) r.cloud.push_back(Vec3(5 + 0.01 * i, 1, 1.5), Vec3(0, -0.2, 0), 0);
  r.cloud.stamp_s = t_s;
  return r;
}

bool Alive(pid_t pid) { return pid > 0 && ::kill(pid, 0) == 0; }

ProcessPlannerOptions Options(std::vector<std::string> command) {
  ProcessPlannerOptions o;
  o.name = "test";
  o.command = std::move(command);
  o.context = PaperContext();
  o.timeout_s = 10.0;
  return o;
}

double MaxSpeed(const PiecewisePolynomial& p) {
  double v = 0.0;
  for (double t = p.t_begin(); t <= p.t_end(); t += 0.01) v = std::max(v, p.velocity(t).norm());
  return v;
}

TEST(ProcessPlanner, PythonExampleFliesTowardTheGoalFromTheStartWithinItsCaps) {
  ProcessPlanner planner(Options({"python3", kSource + "/examples/process/wait_or_go.py"}));
  planner.reset(7);
  ASSERT_EQ(planner.failure(), "");
  PlanRequest r = Request(0.0);
  const PlanResult out = planner.plan(r);
  ASSERT_EQ(out.status, PlanStatus::kNewTrajectory) << out.message;
  ASSERT_EQ(out.mode_switches.size(), 1u);
  EXPECT_EQ(out.mode_switches[0], PlannerMode::kInitial);
  EXPECT_NEAR(out.trajectory.t_begin(), r.start.t_s, 1e-9);
  EXPECT_LT((out.trajectory.position(r.start.t_s) - r.start.p).norm(), 1e-9);
  EXPECT_GT(out.trajectory.position(out.trajectory.t_end()).x(), 1.0);
  EXPECT_LE(MaxSpeed(out.trajectory), 1.05 * PaperContext().speed_cap_mps);
  // A second cycle without a mode change reports no mode entry.
  const PlanResult again = planner.plan(Request(0.2));
  EXPECT_EQ(again.status, PlanStatus::kNewTrajectory) << again.message;
  EXPECT_TRUE(again.mode_switches.empty());
}

TEST(ProcessPlanner, PythonExampleWaitsForACrossingObstacleAndStaysClearOfItsPrediction) {
  ProcessPlanner planner(Options({"python3", kSource + "/examples/process/wait_or_go.py"}));
  planner.reset(7);
  PlanRequest r = Request(0.0);
  TrackedObstacle o;  // crosses the straight line 2 m ahead, from the left, at 0.6 m/s
  o.id = 4;
  o.center = Vec3(2.0, 2.0, 2.5);
  o.size = Vec3(1.1, 1.1, 5.0);
  o.velocity = Vec3(0, -0.6, 0);
  r.obstacles.push_back(o);
  const PlanResult out = planner.plan(r);
  ASSERT_EQ(out.status, PlanStatus::kNewTrajectory) << out.message;
  ASSERT_FALSE(out.mode_switches.empty());
  EXPECT_NE(out.mode_switches.back(), PlannerMode::kInitial) << out.message;
  const double reach = 0.5 * (1.1 - 0.5) + 0.3;  // obstacle radius + vehicle radius
  for (double t = r.t_now_s; t <= r.t_now_s + 3.0; t += 0.05) {
    const Vec3 c = o.center + o.velocity * (t - r.t_now_s);
    const Vec3 p = out.trajectory.position(t);
    EXPECT_GT(std::hypot(p.x() - c.x(), p.y() - c.y()), reach) << "t = " << t;
  }
}

struct HostileCase {
  const char* mode;
  const char* expected;  // a part of the error message
};

class HostilePlanner : public ::testing::TestWithParam<HostileCase> {};

TEST_P(HostilePlanner, IsAnErrorNamingTheProblemAndLeavesNoProcess) {
  ProcessPlannerOptions o = Options({"python3", kHostile, GetParam().mode});
  o.timeout_s = 6.0;  // generous for a loaded machine; never_answers waits it out once
  o.max_line_bytes = std::size_t{1} << 20;
  ProcessPlanner planner(o);
  planner.reset(1);
  const pid_t pid = planner.pid();
  PlanResult out;
  for (int i = 0; i < 3 && out.status != PlanStatus::kError; ++i) out = planner.plan(Request(0.2 * i));
  ASSERT_EQ(out.status, PlanStatus::kError);
  EXPECT_NE(out.message.find(GetParam().expected), std::string::npos) << out.message;
  EXPECT_NE(out.message.find("process planner 'test'"), std::string::npos) << out.message;
  planner.Finish();
  EXPECT_FALSE(Alive(pid));
}

INSTANTIATE_TEST_SUITE_P(
    Modes, HostilePlanner,
    ::testing::Values(HostileCase{"exit_at_once", "exited with status 3"},
                      HostileCase{"exit_mid_trial", "exited with status 4"},
                      HostileCase{"garbage", "not a JSON object"},
                      HostileCase{"wrong_shape", "N + 1 breaks"},
                      HostileCase{"nan_coefficient", "not a JSON object"},
                      HostileCase{"huge_number", "invalid plan reply"},
                      HostileCase{"past_start", "(in the past)"},
                      HostileCase{"huge_line", "longer than 1048576 bytes"},
                      HostileCase{"never_answers", "no plan reply within 6 s (timeout_s)"},
                      HostileCase{"close_stdout", "closed its output before its plan reply"},
                      HostileCase{"wrong_version", "protocol version mismatch: the planner speaks 2, spotsim speaks 1"}),
    [](const ::testing::TestParamInfo<HostileCase>& p) { return std::string(p.param.mode); });

TEST(ProcessPlanner, EndlessStderrIsCappedAndDoesNotBlockTheExchange) {
  const std::string log = ::testing::TempDir() + "/endless.stderr";
  std::remove(log.c_str());
  ProcessPlannerOptions o = Options({"python3", kHostile, "endless_stderr"});
  o.stderr_path = log;
  o.stderr_cap_bytes = 100000;
  ProcessPlanner planner(o);
  planner.reset(1);
  for (int i = 0; i < 3; ++i) {
    const PlanResult out = planner.plan(Request(0.2 * i));
    ASSERT_EQ(out.status, PlanStatus::kKeepTrajectory) << out.message;
  }
  planner.Finish();
  EXPECT_EQ(std::filesystem::file_size(log), 100000u);
}

TEST(ProcessPlanner, AStderrFolderHoldsOneLogPerTrialNamedByTheSeed) {
  const std::string dir = ::testing::TempDir() + "/stderr_logs_" + std::to_string(::getpid()) + "/";
  ProcessPlannerOptions o = Options({"python3", kHostile, "endless_stderr"});
  o.stderr_path = dir;
  o.stderr_cap_bytes = 1000;
  ProcessPlanner planner(o);
  for (std::uint64_t seed : {11u, 12u}) {
    planner.reset(seed);
    ASSERT_EQ(planner.plan(Request(0.0)).status, PlanStatus::kKeepTrajectory);
    planner.Finish();
  }
  EXPECT_EQ(std::filesystem::file_size(dir + "test-11.stderr"), 1000u);
  EXPECT_EQ(std::filesystem::file_size(dir + "test-12.stderr"), 1000u);
}

TEST(ProcessPlanner, AChildForkedByThePlannerDoesNotOutliveIt) {
  const std::string transcript = ::testing::TempDir() + "/fork.jsonl";
  std::remove(transcript.c_str());
  ProcessPlannerOptions o = Options({"python3", kHostile, "fork_child"});
  o.transcript_path = transcript;
  ProcessPlanner planner(o);
  planner.reset(1);
  ASSERT_EQ(planner.failure(), "");
  // The hostile planner names its child in its hello reply ("child-<pid>").
  std::ifstream in(transcript);
  std::string line, text;
  while (std::getline(in, line)) text += line;
  const auto at = text.find("child-");
  ASSERT_NE(at, std::string::npos) << text;
  const pid_t child = static_cast<pid_t>(std::atol(text.c_str() + at + 6));
  ASSERT_TRUE(Alive(child));
  planner.Finish();
  // Dead: no /proc entry, or a zombie waiting for its new parent to reap it.
  bool dead = false;
  for (int i = 0; i < 200 && !dead; ++i) {
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    dead = !stat.good() || s.empty() || (close != std::string::npos && s.size() > close + 2 && s[close + 2] == 'Z');
    if (!dead) ::usleep(10000);
  }
  EXPECT_TRUE(dead) << "the planner's child " << child << " survived it";
}

TEST(ProcessPlanner, ACommandThatCannotRunIsAnError) {
  ProcessPlanner missing(Options({"/nonexistent/planner"}));
  missing.reset(1);
  EXPECT_NE(missing.plan(Request(0)).message.find("cannot execute '/nonexistent/planner'"), std::string::npos);
  std::string error;
  EXPECT_EQ(ResolveProgram("no-such-program-here", "", &error), "");
  EXPECT_NE(error.find("not found in PATH"), std::string::npos);
  EXPECT_EQ(ResolveProgram("docs/README.md", kSource, &error), "");
  EXPECT_NE(error.find("is not an executable file"), std::string::npos);
  EXPECT_EQ(ResolveProgram("examples/process/wait_or_go.py", kSource, &error),
            kSource + "/examples/process/wait_or_go.py");
  EXPECT_FALSE(ResolveProgram("sh", "", &error).empty());
}

TEST(ProcessProtocol, EveryMessageOfAShortRunMatchesTheSchema) {
  const std::string transcript = ::testing::TempDir() + "/transcript.jsonl";
  std::remove(transcript.c_str());
  ProcessPlannerOptions o = Options({"python3", kSource + "/examples/process/wait_or_go.py"});
  o.transcript_path = transcript;
  {
    ProcessPlanner planner(o);
    planner.reset(3);
    PlanRequest r = Request(0.0);
    TrackedObstacle ob;
    ob.id = 1;
    ob.center = Vec3(2.0, 2.0, 2.5);
    ob.size = Vec3(1.1, 1.1, 5.0);
    ob.velocity = Vec3(0, -0.6, 0);
    for (int i = 0; i < 4; ++i) {
      r = Request(0.2 * i);
      if (i >= 2) r.obstacles.push_back(ob);
      ASSERT_NE(planner.plan(r).status, PlanStatus::kError);
    }
  }
  // Independent check: Debian's python3-jsonschema validates each line against the definition of
  // its direction and type.
  const std::string cmd = "/usr/bin/python3 - " + kSource + "/docs/process-protocol.schema.json " + transcript +
                          " <<'EOF'\n"
                          "import json, sys, jsonschema\n"
                          "schema = json.load(open(sys.argv[1]))\n"
                          "names = {('>', 'hello'): 'hello_request', ('<', 'hello'): 'hello_reply',\n"
                          "         ('>', 'plan'): 'plan_request', ('<', 'plan'): 'plan_reply', ('>', 'bye'): 'bye_request'}\n"
                          "n = 0\n"
                          "for line in open(sys.argv[2]):\n"
                          "    d, text = line[0], line[2:]\n"
                          "    msg = json.loads(text)\n"
                          "    sub = dict(schema); sub['$ref'] = '#/$defs/' + names[(d, msg['type'])]; sub.pop('anyOf')\n"
                          "    jsonschema.validate(msg, sub, cls=jsonschema.Draft202012Validator)\n"
                          "    n += 1\n"
                          "assert n == 11, n\n"
                          "EOF";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(ProcessProtocol, CloudEncodingMatchesPythonsBase64OfLittleEndianFloats) {
  // base64.b64encode(struct.pack('<6f', 1, 2, 3, -0.5, 1e-3, 65504)), computed by Python.
  const std::vector<Vec3> points = {Vec3(1, 2, 3), Vec3(-0.5, 1e-3, 65504)};
  EXPECT_EQ(EncodeF32Base64(points), "AACAPwAAAEAAAEBAAAAAv28SgzoA4H9H");
  std::vector<Vec3> back;
  ASSERT_TRUE(DecodeF32Base64("AACAPwAAAEAAAEBAAAAAv28SgzoA4H9H", &back));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].x(), -0.5);
  EXPECT_EQ(back[1].y(), static_cast<double>(1e-3f));
  for (std::size_t n : {0, 1, 7, 100}) {  // every padding length
    std::vector<Vec3> cloud;
    for (std::size_t i = 0; i < n; ++i) cloud.push_back(Vec3(0.5 * i, -1.0 * i, 0.25));
    ASSERT_TRUE(DecodeF32Base64(EncodeF32Base64(cloud), &back));
    ASSERT_EQ(back.size(), n);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(back[i], cloud[i]);
  }
  EXPECT_FALSE(DecodeF32Base64("AAC", &back));
  EXPECT_FALSE(DecodeF32Base64("AA*A", &back));
}

TEST(ProcessProtocol, WaypointsBecomeAC2TrajectoryThroughEveryWaypoint) {
  std::vector<Waypoint> w;
  for (int i = 0; i < 6; ++i) {
    const double t = 1.0 + 0.3 * i + 0.05 * i * i;
    w.push_back({t, Vec3(std::sin(t), t * t, 0.5 * t), Vec3(std::cos(t), 2 * t, 0.5)});
  }
  const Vec3 a0(0.1, -0.2, 0.3);
  const PiecewisePolynomial p = WaypointsToTrajectory(w, a0);
  ASSERT_EQ(p.num_pieces(), 5);
  EXPECT_LT((p.acceleration(w[0].t_s) - a0).norm(), 1e-9);
  EXPECT_LT(p.acceleration(w.back().t_s - 1e-12).norm(), 1e-6);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_LT((p.position(w[i].t_s) - w[i].p).norm(), 1e-9);
    EXPECT_LT((p.velocity(w[i].t_s) - w[i].v).norm(), 1e-9);
  }
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {  // left and right limits agree up to a
    const double t = w[i].t_s, e = 1e-7;
    for (int d = 0; d <= 2; ++d) EXPECT_LT((p.evaluate(t - e, d) - p.evaluate(t + e, d)).norm(), 1e-4) << d;
    const Vec3 expected = (w[i + 1].v - w[i - 1].v) / (w[i + 1].t_s - w[i - 1].t_s);
    EXPECT_LT((p.acceleration(t) - expected).norm(), 1e-9);
  }
  EXPECT_TRUE(WaypointsToTrajectory({w[0]}, a0).empty());
  EXPECT_TRUE(WaypointsToTrajectory({w[1], w[0]}, a0).empty());
}

TEST(ProcessProtocol, ReplyDecodingRefusesATrajectoryAwayFromTheStart) {
  PlanRequest r = Request(0.0);
  PlanResult out;
  std::string error;
  const std::string far = R"({"type":"plan","status":"new_trajectory","trajectory":{"breaks":[0.05,1.05],)"
                          R"("coeffs":[[0.5,0,0,1.5,0]]}})";
  EXPECT_FALSE(DecodePlanReply(far, r, &out, &error));  // 5 numbers: not 3 x (deg + 1)
  const std::string away = R"({"type":"plan","status":"new_trajectory","trajectory":{"breaks":[0.05,1.05],)"
                           R"("coeffs":[[0.5,0, 0,0, 1.5,0]]}})";
  EXPECT_FALSE(DecodePlanReply(away, r, &out, &error));
  EXPECT_NE(error.find("m away from the start"), std::string::npos) << error;
  const std::string ok = R"({"type":"plan","status":"new_trajectory","modes":["initial","backup"],)"
                         R"("trajectory":{"breaks":[0.05,1.05],"coeffs":[[0,1, 0,0, 1.5,0]]}})";
  ASSERT_TRUE(DecodePlanReply(ok, r, &out, &error)) << error;
  EXPECT_EQ(out.mode_switches, (std::vector<PlannerMode>{PlannerMode::kInitial, PlannerMode::kBackup}));
  EXPECT_NEAR(out.trajectory.position(1.05).x(), 1.0, 1e-12);
  EXPECT_FALSE(DecodePlanReply(R"({"type":"plan","status":"keep","modes":["flying"]})", r, &out, &error));
  EXPECT_NE(error.find("unknown mode"), std::string::npos);
}

TEST(ProcessProtocol, HelloDecodingComparesTheWholeVersionNumber) {
  HelloReply reply;
  std::string error;
  ASSERT_TRUE(DecodeHelloReply(R"({"type":"hello","protocol":1,"name":"p"})", &reply, &error)) << error;
  EXPECT_EQ(reply.protocol, 1);
  EXPECT_EQ(reply.name, "p");
  // 2^32 + 1 and 2^64 - 2^32 + 1 are 1 in their low 32 bits; -1 and 2 are plainly not 1.
  for (const char* v : {"4294967297", "18446744069414584321", "-1", "2", "1.0"}) {
    EXPECT_FALSE(DecodeHelloReply(std::string(R"({"type":"hello","protocol":)") + v + R"(,"name":"p"})", &reply, &error))
        << v;
  }
}

}  // namespace
}  // namespace spot::process
