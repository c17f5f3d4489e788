// The worlds and trial records of fixed seeds, pinned by recorded hashes: any compiler, standard
// library or platform that draws other random numbers (e.g. evaluates two draws in one expression
// in another order) or flies another trajectory fails here. CI runs this test built with GCC and
// with Clang (.ci/run, lane "clang").
//
// Re-recording after an intended change (a new spawn rule, a change to `straight` or the loop):
//   build/bin/tests/spot_determinism_tests
// prints every actual hash on failure; paste them below and say why in the commit message.
#include <gtest/gtest.h>

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>

#include "spot/bench/trial.hpp"
#include "spot/core/rng.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"

namespace spot::bench {
namespace {

// FNV-1a over bytes, fed explicitly little-endian so that the hash is platform-independent.
class Hasher {
 public:
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) byte(static_cast<unsigned char>(v >> (8 * i)));
  }
  // The exact bits of a double (no formatting, no rounding).
  void f64(double d) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &d, sizeof bits);
    u64(bits);
  }
  void str(const std::string& s) {
    u64(s.size());
    for (char c : s) byte(static_cast<unsigned char>(c));
  }
  std::uint64_t value() const { return h_; }

 private:
  void byte(unsigned char b) { h_ = (h_ ^ b) * 0x100000001b3ULL; }
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

std::string Hex(std::uint64_t v) {
  char buf[16];
  const auto end = std::to_chars(buf, buf + 16, v, 16).ptr;
  const std::string digits(buf, end);
  return std::string(16 - digits.size(), '0') + digits;
}

scenario::ScenarioSpec Paper() {
  const scenario::LoadResult r = scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/paper.yaml");
  EXPECT_TRUE(r.ok());
  return r.spec;
}

// The world definition: every cylinder's radius, height, centre and velocity, plus the arena.
std::uint64_t WorldHash(const WorldDef& w) {
  Hasher h;
  h.u64(w.cylinders.size());
  for (const CylinderDef& c : w.cylinders) {
    h.f64(c.radius_m);
    h.f64(c.height_m);
    h.f64(c.center_xy.x());
    h.f64(c.center_xy.y());
    h.f64(c.velocity_xy.x());
    h.f64(c.velocity_xy.y());
  }
  for (int a = 0; a < 3; ++a) {
    h.f64(w.start[a]);
    h.f64(w.goal[a]);
  }
  return h.value();
}

// The trial record minus the wall-time columns (plan_ms_median, plan_ms_max, wall_s): the columns
// of docs/modules.md's contract, taken from the record itself so that columns appended to
// trials.csv later do not change the hash.
std::uint64_t RecordHash(const TrialRecord& r) {
  Hasher h;
  h.str(r.scenario);
  h.str(r.method);
  h.u64(static_cast<std::uint64_t>(r.obstacles));
  h.u64(static_cast<std::uint64_t>(r.trial));
  h.u64(r.seed);
  h.str(to_string(r.outcome));
  h.str(to_string(r.collision_with));
  h.f64(r.path_length_m);
  h.f64(r.flight_time_s);
  h.u64(static_cast<std::uint64_t>(r.replans));
  h.u64(static_cast<std::uint64_t>(r.backups));
  h.f64(r.min_clearance_m);
  h.u64(static_cast<std::uint64_t>(r.plan_calls));
  h.str(r.message);
  return h.value();
}

// paper.yaml, campaign seed 1, trials 0..9 at 10 / 20 / 30 obstacles.
struct WorldCase {
  int obstacles;
  int trial;
  const char* hash;
};
const WorldCase kWorlds[] = {
#include "determinism_worlds.inc"
};

TEST(Determinism, PaperWorldsMatchRecordedHashes) {
  const scenario::ScenarioSpec spec = Paper();
  std::string actual;
  int mismatches = 0;
  for (const WorldCase& w : kWorlds) {
    const std::uint64_t seed = scenario::TrialSeed(1, spec.name, w.obstacles, w.trial);
    const std::string h = Hex(WorldHash(scenario::GenerateWorld(spec, w.obstacles, seed)));
    if (h != w.hash) ++mismatches;
    actual += "    {" + std::to_string(w.obstacles) + ", " + std::to_string(w.trial) + ", \"" + h + "\"},\n";
  }
  EXPECT_EQ(mismatches, 0) << "world hashes differ; actual (bench/loop/tests/determinism_worlds.inc):\n"
                           << actual;
  EXPECT_EQ(std::size(kWorlds), 30u);
}

// Three whole `straight` trials (nobody tunes `straight`: it flies the line at top speed).
// Recorded again when min_clearance_m became the body's at its attitude (session 8): all 30
// straight rows of paper.yaml trials 0-9 were equal to 5270795's but for that column.
struct RecordCase {
  int obstacles;
  int trial;
  const char* hash;
};
const RecordCase kRecords[] = {
    {10, 0, "b37705170c5b23be"},
    {20, 4, "e4ccc315c75021de"},
    {30, 9, "ad4d2046eda4a295"},
};

TEST(Determinism, StraightTrialRecordsMatchRecordedHashes) {
  const scenario::ScenarioSpec spec = Paper();
  const loop::MethodRegistry registry = loop::BuiltinMethods();
  for (const RecordCase& rc : kRecords) {
    TrialConfig c;
    c.scenario = &spec;
    c.method.name = "straight";
    c.obstacles = rc.obstacles;
    c.trial = rc.trial;
    c.seed = scenario::TrialSeed(1, spec.name, rc.obstacles, rc.trial);
    c.world = scenario::GenerateWorld(spec, rc.obstacles, c.seed);
    c.methods = &registry;
    TrialRecord r = RunTrial(c);
    // The failure cause's evidence (issue 23) was appended to the message after these hashes were
    // recorded; without it the record must be the recorded one (the flight did not change).
    if (r.outcome != Outcome::kSuccess) {
      EXPECT_NE(r.failure_cause, FailureCause::kNone);
      const std::size_t at = r.message.find("; cause ");
      ASSERT_NE(at, std::string::npos) << r.message;
      const std::size_t end = r.message.find("; ", at + 2);
      r.message.erase(at, end == std::string::npos ? std::string::npos : end - at);
    }
    EXPECT_EQ(Hex(RecordHash(r)), rc.hash)
        << "straight " << rc.obstacles << "/" << rc.trial << ": outcome " << to_string(r.outcome) << ", "
        << r.path_length_m << " m, " << r.flight_time_s << " s, message '" << r.message << "'";
  }
}

}  // namespace
}  // namespace spot::bench
