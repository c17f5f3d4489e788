// A hand-written trace in the format of results/SCHEMA.md ("Trace files") read back field by field,
// frame selection at given times, malformed traces reported as FILE:LINE:COL (JSON through simdjson),
// numbers of the outcome in their source spelling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "spot/core/rng.hpp"
#include "spot/trace/trace_reader.hpp"

namespace spot::trace {
namespace {

// Written by hand following SCHEMA.md: header, states every 0.5 s, a cloud, a tracked line, mode
// switches, two plans (one with a quadratic trajectory, path and corridor), an outcome.
const char* kTrace = R"({"type":"header","scenario":"paper","method":"spot","obstacles":2,"trial":3,"seed":18446744073709551557,"arena":{"lo":[0,-8,0],"hi":[16,8,5]},"start":[0,0,1.5],"goal":[16,0,1.5],"vehicle_radius_m":0.3,"vehicle_height_m":0.1,"sensing_range_m":6,"cylinders":[{"center_xy":[4,1],"radius_m":0.4,"height_m":5,"velocity_xy":[0.5,0]},{"center_xy":[15.5,-2],"radius_m":0.25,"height_m":5,"velocity_xy":[1,0]}]}
{"type":"state","t":0,"p":[0,0,1.5],"v":[0,0,0],"q":[1,0,0,0],"rpm":[14468,14468,14468,14468],"ref":[0,0,1.5]}

{"type":"mode","t":0,"from":"idle","to":"initial"}
{"type":"cloud","t":0,"points":[[3.6,1,1],[4,0.6,2],[10,3,0]],"dynamic":[1,1,0]}
{"type":"tracked","t":0,"boxes":[{"id":0,"c":[4,1,2.5],"s":[1.3,1.3,5],"v":[0.5,0,0]}]}
{"type":"plan","t":0,"status":"new_trajectory","mode":"incremental","work":1234,"message":"","trajectory":{"breaks":[0,2,4],"coeffs":[[0,1,0, 0,0,0, 1.5,0,0],[2,1,0, 0,0.5,0, 1.5,0,0]]},"path":[[0,0,1.5,0],[2,0,1.5,2],[4,1,1.5,4]],"corridor":[{"A":[[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]],"b":[2.5,0.5,1,1,2.5,-0.5],"t0":0,"t1":2}]}
{"type":"mode","t":0.01,"from":"initial","to":"incremental"}
{"type":"state","t":0.5,"p":[0.5,0,1.5],"v":[1,0,0],"q":[0.9238795,0,0,0.3826834],"rpm":[1,2,3,4],"ref":[0.5,0,1.5]}
{"type":"state","t":1.0,"p":[1,0,1.5],"v":[1,0,0],"q":[1,0,0,0],"rpm":[1,2,3,4],"ref":[1,0,1.5]}
{"type":"plan","t":1.0,"status":"keep_trajectory","mode":"incremental","work":10,"message":"still fine"}
{"type":"state","t":1.5,"p":[1.5,0.1,1.5],"v":[1,0,0],"q":[1,0,0,0],"rpm":[1,2,3,4],"ref":[1.5,0,1.5]}
{"type":"outcome","scenario":"paper","method":"spot","obstacles":2,"trial":3,"seed":18446744073709551557,"outcome":"success","min_clearance_m":0.25,"message":"ok"}
)";

Trace MustParse(const std::string& text) {
  Trace t;
  TraceError e;
  EXPECT_TRUE(ParseTrace(text, "mem.jsonl", &t, &e)) << e.to_string();
  return t;
}

TraceError MustFail(const std::string& text) {
  Trace t;
  TraceError e;
  EXPECT_FALSE(ParseTrace(text, "bad.jsonl", &t, &e)) << "accepted:\n" << text;
  return e;
}

TEST(TraceReader, HandWrittenTraceReadsBackEveryField) {
  const Trace t = MustParse(kTrace);
  const TraceHeader& h = t.header;
  EXPECT_EQ(h.scenario, "paper");
  EXPECT_EQ(h.method, "spot");
  EXPECT_EQ(h.obstacles, 2);
  EXPECT_EQ(h.trial, 3);
  EXPECT_EQ(h.seed, 18446744073709551557ull);
  EXPECT_EQ(h.arena.lo, Vec3(0, -8, 0));
  EXPECT_EQ(h.arena.hi, Vec3(16, 8, 5));
  EXPECT_EQ(h.goal, Vec3(16, 0, 1.5));
  EXPECT_DOUBLE_EQ(h.vehicle_radius_m, 0.3);
  EXPECT_DOUBLE_EQ(h.sensing_range_m, 6.0);
  ASSERT_EQ(h.cylinders.size(), 2u);
  EXPECT_EQ(h.cylinders[0].center_xy, Vec2(4, 1));
  EXPECT_DOUBLE_EQ(h.cylinders[1].radius_m, 0.25);
  EXPECT_EQ(h.cylinders[1].velocity_xy, Vec2(1, 0));

  ASSERT_EQ(t.states.size(), 4u);
  EXPECT_EQ(t.states[1].p, Vec3(0.5, 0, 1.5));
  EXPECT_NEAR(t.states[1].q.z(), 0.3826834, 1e-6);
  EXPECT_NEAR(t.states[1].q.norm(), 1.0, 1e-12);
  EXPECT_EQ(t.states[1].rpm[3], 4.0);

  ASSERT_EQ(t.clouds.size(), 1u);
  ASSERT_EQ(t.clouds[0].points.size(), 3u);
  EXPECT_EQ(t.clouds[0].dynamic, (std::vector<std::uint8_t>{1, 1, 0}));
  EXPECT_FLOAT_EQ(t.clouds[0].points[2].x(), 10.0f);

  ASSERT_EQ(t.tracked.size(), 1u);
  EXPECT_EQ(t.tracked[0].boxes[0].size, Vec3(1.3, 1.3, 5));

  ASSERT_EQ(t.modes.size(), 2u);
  EXPECT_EQ(t.modes[1].to, "incremental");

  ASSERT_EQ(t.plans.size(), 2u);
  const TracePlan& p = t.plans[0];
  EXPECT_EQ(p.status, "new_trajectory");
  EXPECT_EQ(p.work, 1234);
  ASSERT_EQ(p.trajectory.num_pieces(), 2);
  EXPECT_EQ(p.trajectory.degree(), 2);
  // Piece 0: x = tau, piece 1: x = 2 + tau, y = 0.5 tau^2 (row-major, lowest power first).
  EXPECT_NEAR(p.trajectory.position(1.0).x(), 1.0, 1e-12);
  EXPECT_NEAR(p.trajectory.position(3.0).x(), 3.0, 1e-12);
  EXPECT_NEAR(p.trajectory.position(3.0).y(), 0.5, 1e-12);
  EXPECT_NEAR(p.trajectory.position(3.0).z(), 1.5, 1e-12);
  ASSERT_EQ(p.path.size(), 3u);
  EXPECT_EQ(p.path[2].t_s, 4.0);
  ASSERT_EQ(p.corridor.size(), 1u);
  EXPECT_EQ(p.corridor[0].num_faces(), 6);
  EXPECT_TRUE(p.corridor[0].contains(Vec3(1, 0, 1.5)));
  EXPECT_FALSE(p.corridor[0].contains(Vec3(3, 0, 1.5)));
  EXPECT_EQ(p.corridor[0].t_end_s, 2.0);
  EXPECT_TRUE(t.plans[1].trajectory.empty());
  EXPECT_EQ(t.plans[1].message, "still fine");

  ASSERT_FALSE(t.outcome.empty());
  EXPECT_EQ(t.outcome[0].first, "scenario");
  bool found_seed = false;
  for (const auto& kv : t.outcome)
    if (kv.first == "seed") found_seed = (kv.second == "18446744073709551557");
  EXPECT_TRUE(found_seed);
  EXPECT_DOUBLE_EQ(t.t_end_s(), 1.5);
  EXPECT_EQ(t.unknown_lines, 0);
}

TEST(TraceReader, FrameAtPicksNearestStateAndLatestPlan) {
  const Trace t = MustParse(kTrace);
  TraceFrame f = FrameAt(t, 0.7);
  ASSERT_NE(f.state, nullptr);
  EXPECT_DOUBLE_EQ(f.state->t_s, 0.5);  // 0.5 is nearer than 1.0
  EXPECT_EQ(f.flown_path.size(), 2u);   // states at 0 and 0.5
  EXPECT_EQ(f.mode, "incremental");
  ASSERT_NE(f.active_plan, nullptr);
  EXPECT_EQ(f.active_plan->status, "new_trajectory");
  EXPECT_EQ(f.corridor_plan, f.active_plan);
  ASSERT_NE(f.cloud, nullptr);

  f = FrameAt(t, 0.8);
  EXPECT_DOUBLE_EQ(f.state->t_s, 1.0);
  // The keep_trajectory plan at 1.2 carries no trajectory: the active one is still the first.
  f = FrameAt(t, 1.2);
  EXPECT_EQ(f.active_plan, &t.plans[0]);
  f = FrameAt(t, 99.0);
  EXPECT_DOUBLE_EQ(f.state->t_s, 1.5);
  EXPECT_EQ(f.flown_path.size(), 4u);
  f = FrameAt(t, -1.0);
  EXPECT_DOUBLE_EQ(f.state->t_s, 0.0);  // nearest, even before the first line
  EXPECT_TRUE(f.flown_path.empty());
  EXPECT_EQ(f.active_plan, nullptr);
  EXPECT_EQ(f.mode, "idle");
}

TEST(TraceReader, NullNumbersReadAsNaNSoADivergedPlanStaysReadable) {
  // bench/loop's writer emits null for non-finite numbers (JSON has no NaN).
  const std::string text = std::string(R"({"type":"header","arena":{"lo":[0,0,0],"hi":[1,1,1]}})") + "\n" +
                           R"({"type":"plan","t":1,"status":"error","trajectory":{"breaks":[1,2],"coeffs":[[[null,0],[0,0],[0,0]]]},"corridor":[{"A":[[1,0,0],[-1,0,0],[0,1,0],[0,-1,0],[0,0,1],[0,0,-1]],"b":[1,0,1,0,1,0],"t0":null,"t1":null}]})" +
                           "\n";
  const Trace t = MustParse(text);
  ASSERT_EQ(t.plans.size(), 1u);
  EXPECT_FALSE(t.plans[0].trajectory.all_finite());
  EXPECT_TRUE(std::isinf(t.plans[0].corridor[0].t_end_s));  // unbounded window
}

TEST(TraceReader, OutOfOrderLinesAreSortedByTime) {
  const std::string text = std::string(R"({"type":"header","arena":{"lo":[0,0,0],"hi":[1,1,1]}})") +
                           "\n" + R"({"type":"state","t":2,"p":[2,0,0]})" + "\n" +
                           R"({"type":"state","t":1,"p":[1,0,0]})" + "\n" +
                           R"({"type":"future_kind","t":1})" + "\n";
  const Trace t = MustParse(text);
  ASSERT_EQ(t.states.size(), 2u);
  EXPECT_EQ(t.states[0].t_s, 1.0);
  EXPECT_EQ(t.unknown_lines, 1);
}

TEST(TraceReader, MalformedLinesReportFileLineColumn) {
  const std::string header = R"({"type":"header","arena":{"lo":[0,0,0],"hi":[1,1,1]}})";
  // JSON syntax error on line 3 (blank line 2 still counts). simdjson reports no position inside
  // the line: the column is that of the line's first non-blank byte.
  TraceError e = MustFail(header + "\n\n  {\"type\":\"state\",\"t\":1,\"p\":[1,2 3]}\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 3);
  EXPECT_EQ(e.to_string().rfind("bad.jsonl:3:3: error: invalid JSON: ", 0), 0u) << e.to_string();

  e = MustFail(header + "\n{\"type\":\"state\",\"t\":1,\"p\":[1,2]}\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(e.message.find("'p' must have 3 numbers"), std::string::npos) << e.message;

  e = MustFail(header + "\n{\"type\":\"state\",\"p\":[1,2,3]}\n");
  EXPECT_NE(e.message.find("missing field 't'"), std::string::npos) << e.message;

  e = MustFail("{\"type\":\"state\",\"t\":0,\"p\":[1,2,3]}\n");
  EXPECT_NE(e.message.find("header"), std::string::npos);

  e = MustFail(header + "\n[1,2]\n");
  EXPECT_EQ(e.line, 2);

  e = MustFail(header + "\n{\"type\":\"cloud\",\"t\":0,\"points\":[[0,0,0]],\"dynamic\":[1,0]}\n");
  EXPECT_NE(e.message.find("dynamic"), std::string::npos);

  // Breaks not increasing: PiecewisePolynomial refuses, the reader reports instead of throwing.
  e = MustFail(header +
               "\n{\"type\":\"plan\",\"t\":0,\"trajectory\":{\"breaks\":[1,0],\"coeffs\":[[0,0,0]]}}\n");
  EXPECT_NE(e.message.find("trajectory"), std::string::npos) << e.message;

  e = MustFail("");
  EXPECT_NE(e.message.find("header"), std::string::npos);

  e = MustFail(header + "\n{\"type\":\"state\",\"t\":null,\"p\":[1,2,3]}\n");
  EXPECT_NE(e.message.find("finite"), std::string::npos) << e.message;

  e = MustFail(header + "\n{\"type\":\"plan\",\"t\":0,\"corridor\":[{\"A\":[[1,0,0]],\"b\":[1,2]}]}\n");
  EXPECT_NE(e.message.find("rows"), std::string::npos) << e.message;
}

TEST(TraceReader, EveryKindOfMalformedJsonIsAnErrorOnItsLine) {
  // RFC 8259 violations simdjson rejects, each on line 2 after a valid header: a clear message naming
  // the line, never a crash. A bare NaN is among them: writers emit null for non-finite numbers.
  const std::string header = R"({"type":"header","arena":{"lo":[0,0,0],"hi":[1,1,1]}})";
  const std::string bad[] = {
      R"({"type":"state","t":1,"p":[1,2,3],})",      // trailing comma
      R"({"type":"state","t":NaN,"p":[1,2,3]})",     // bare NaN
      R"({"type":"state","t":Infinity,"p":[1,2,3]})",
      R"({"type":"state","t":01,"p":[1,2,3]})",      // leading zero
      R"({'type':'state'})",                         // single quotes
      R"({"type":"state","t":1,"p":[1,2,3])",        // unclosed object
      R"({"type":"sta)",                              // unclosed string
      "{\"type\":\"st\xff\xfe\",\"t\":1}",           // invalid UTF-8
      R"({"type":"state"} {"type":"state"})",        // two documents on one line
      std::string(100000, '[') + std::string(100000, ']'),  // nesting deeper than the parser allows
  };
  for (const std::string& line : bad) {
    const TraceError e = MustFail(header + "\n" + line + "\n" + header + "\n");
    EXPECT_EQ(e.line, 2) << line.substr(0, 60);
    EXPECT_GE(e.column, 1);
    EXPECT_EQ(e.to_string().rfind("bad.jsonl:2:", 0), 0u) << e.to_string();
    EXPECT_NE(e.message.find("invalid JSON"), std::string::npos) << e.message;
  }
}

TEST(TraceReader, OutcomeKeepsNumbersInTheirSourceSpelling) {
  // The DOM keeps only values; the outcome text must be the writer's spelling (0.10 is not 0.1, 1e-3
  // not 0.001, a 64-bit seed not a rounded double).
  const std::string text = std::string(R"({"type":"header","arena":{"lo":[0,0,0],"hi":[1,1,1]}})") + "\n" +
                           R"({"type":"outcome", "a":0.10 ,"b":1e-3,"seed":18446744073709551615,"c":-0,"s":"x\"y\u00e9","n":null,"t":true,"arr":[1, 2.50]})" +
                           "\n";
  const Trace t = MustParse(text);
  const std::vector<std::pair<std::string, std::string>> want = {
      {"a", "0.10"}, {"b", "1e-3"}, {"seed", "18446744073709551615"}, {"c", "-0"},
      {"s", "x\"y\xc3\xa9"}, {"n", "null"}, {"t", "true"}, {"arr", "[1, 2.50]"}};
  EXPECT_EQ(t.outcome, want);
}

TEST(TraceReader, SixtyFourBitSeedAndIntegersStayExact) {
  // 2^64 - 1 is not a double; integral numbers spelled with a fraction are integers too.
  const std::string arena = R"("arena":{"lo":[0,0,0],"hi":[1,1,1]})";
  Trace t = MustParse(R"({"type":"header","seed":18446744073709551615,"trial":7.0,)" + arena + "}\n");
  EXPECT_EQ(t.header.seed, 18446744073709551615ull);
  EXPECT_EQ(t.header.trial, 7);
  t = MustParse(R"({"type":"header","seed":9007199254740993,)" + arena + "}\n");
  EXPECT_EQ(t.header.seed, 9007199254740993ull);  // 2^53 + 1
  TraceError e = MustFail(R"({"type":"header","seed":-1,)" + arena + "}\n");
  EXPECT_NE(e.message.find("'seed' must be an unsigned 64-bit integer"), std::string::npos) << e.message;
  e = MustFail(R"({"type":"header","trial":2.5,)" + arena + "}\n");
  EXPECT_NE(e.message.find("'trial' must be an integer"), std::string::npos) << e.message;
  e = MustFail(R"({"type":"header","start":[0,"x",0],)" + arena + "}\n");
  EXPECT_NE(e.message.find("'start' must be a number, not string"), std::string::npos) << e.message;
}

TEST(TraceReader, MutatedTracesNeverCrash) {
  // Random edits of the hand-written trace: each either parses or fails on an existing line with
  // a message; a trace that parses has time-ordered lines.
  Rng rng(11);
  const std::string base = kTrace;
  const std::string alphabet = "{}[]\",:\\u0123456789.eE+-tfnalN \n";
  int lines = 0;
  for (char c : base) lines += c == '\n';
  int failures = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng.uniform_int(4));
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng.uniform_int(s.size() + 1);
      const int op = static_cast<int>(rng.uniform_int(3));
      const char c = alphabet[rng.uniform_int(alphabet.size())];
      if (op == 0 && at < s.size()) s.erase(at, 1);
      else if (op == 1) s.insert(at, 1, c);
      else if (at < s.size()) s[at] = c;
    }
    Trace t;
    TraceError e;
    if (!ParseTrace(s, "m.jsonl", &t, &e)) {
      ++failures;
      EXPECT_GE(e.line, 1);
      EXPECT_LE(e.line, lines + 4);
      EXPECT_FALSE(e.message.empty());
    } else {
      for (std::size_t i = 1; i < t.states.size(); ++i) EXPECT_LE(t.states[i - 1].t_s, t.states[i].t_s);
    }
  }
  EXPECT_GT(failures, 500);  // most edits break a line
}

TEST(TraceReader, ReadsFromFileAndReportsMissingFile) {
  const std::string path = ::testing::TempDir() + "/spot_trace_reader_test.jsonl";
  {
    std::ofstream out(path);
    out << kTrace;
  }
  Trace t;
  TraceError e;
  ASSERT_TRUE(ReadTrace(path, &t, &e)) << e.to_string();
  EXPECT_EQ(t.source, path);
  EXPECT_EQ(t.states.size(), 4u);
  std::remove(path.c_str());
  EXPECT_FALSE(ReadTrace(path + ".missing", &t, &e));
  EXPECT_NE(e.to_string().find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace spot::trace
