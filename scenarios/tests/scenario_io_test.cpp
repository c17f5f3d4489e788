// Scenario parsing and validation: shipped files are valid; bad files report every error with
// its line and column.
#include <gtest/gtest.h>

#include <string>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "spot/scenario/fields.hpp"
#include "spot/scenario/scenario_io.hpp"

namespace spot::scenario {
namespace {

std::string Shipped(const char* name) { return std::string(SPOT_SCENARIO_DIR) + "/" + name; }

std::string AllErrors(const LoadResult& r) {
  std::string s;
  for (const auto& d : r.errors) s += FormatDiagnostic(d) + "\n";
  return s;
}

TEST(ScenarioIo, ShippedFilesAreValid) {
  for (const char* f : {"paper.yaml", "smoke.yaml", "pedestrians.yaml", "static-forest.yaml"}) {
    const LoadResult r = LoadScenarioFile(Shipped(f));
    EXPECT_TRUE(r.ok()) << f << "\n" << AllErrors(r);
  }
}

TEST(ScenarioIo, PaperFileMatchesReferenceSection2) {
  const LoadResult r = LoadScenarioFile(Shipped("paper.yaml"));
  ASSERT_TRUE(r.ok()) << AllErrors(r);
  const ScenarioSpec& s = r.spec;
  EXPECT_EQ(s.name, "paper");
  EXPECT_EQ(s.obstacles.counts, (std::vector<int>{10, 20, 30}));
  EXPECT_DOUBLE_EQ(s.obstacles.diameter_m.lo, 0.4);
  EXPECT_DOUBLE_EQ(s.obstacles.diameter_m.hi, 1.0);
  EXPECT_DOUBLE_EQ(s.obstacles.speed_mps.hi, 0.5);
  EXPECT_DOUBLE_EQ((s.goal - s.start).norm(), 16.0);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 120.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance_m, 1.0);
  EXPECT_DOUBLE_EQ(s.vehicle.collision_radius_m, 0.3);
  EXPECT_EQ(s.campaign.trials, 50);
  EXPECT_EQ(s.campaign.seed, 1u);
  ASSERT_EQ(s.campaign.methods.size(), 5u);
  const std::vector<std::string> names = {"spot", "spot-nobackup", "sogm", "super-5", "super-1"};
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(s.campaign.methods[i].name, names[i]);
  EXPECT_EQ(s.campaign.methods[0].mark.line, 47);  // `methods: [spot, ...]`
}

TEST(ScenarioIo, EveryErrorIsReportedAtOnceWithLineAndColumn) {
  const std::string text =
      "name: t\n"                          // 1
      "obstacels:\n"                       // 2  unknown key -> suggestion
      "  counts: [1]\n"                    // 3
      "time_limit_s: -3\n"                 // 4  out of range
      "vehicle:\n"                         // 5
      "  control_hz: 50\n"                 // 6  does not divide 240
      "campaign:\n"                        // 7
      "  trials: many\n"                   // 8  wrong type
      "  seed: 1\n"                        // 9
      "  seed: 2\n";                       // 10 duplicate
  const LoadResult r = ParseScenarioText(text, "t.yaml");
  const std::string all = AllErrors(r);
  ASSERT_EQ(r.errors.size(), 5u) << all;
  EXPECT_NE(all.find("t.yaml:2:1: error: obstacels: unknown key 'obstacels'; did you mean 'obstacles'?"),
            std::string::npos) << all;
  EXPECT_NE(all.find("t.yaml:4:15: error: time_limit_s:"), std::string::npos) << all;
  EXPECT_NE(all.find("t.yaml:6:15: error: vehicle.control_hz:"), std::string::npos) << all;
  EXPECT_NE(all.find("t.yaml:8:11: error: campaign.trials: expected an integer"), std::string::npos) << all;
  EXPECT_NE(all.find("t.yaml:10:3: error: campaign.seed: duplicate key (first given at line 9)"),
            std::string::npos) << all;
}

TEST(ScenarioIo, NamesArePlainAndNotDotsAlone) {
  // A scenario name names the output folder (out/NAME): ".." would be its parent.
  for (const char* name : {"..", ".", "a/b", "a,b", "\"a b\""}) {
    const LoadResult r = ParseScenarioText(std::string("name: ") + name + "\n", "n.yaml");
    ASSERT_EQ(r.errors.size(), 1u) << name << "\n" << AllErrors(r);
    EXPECT_NE(AllErrors(r).find("n.yaml:1:7: error: name: use letters, digits"), std::string::npos)
        << name << "\n" << AllErrors(r);
  }
  for (const char* name : {"paper", "v1.2", "a_b-c", ".hidden"}) {
    EXPECT_TRUE(ParseScenarioText(std::string("name: ") + name + "\n", "n.yaml").ok()) << name;
  }
}

TEST(ScenarioIo, SyntaxErrorHasItsMark) {
  const LoadResult r = ParseScenarioText("name: t\narena: {lo: [0, 0, 0]\n", "s.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].mark.file, "s.yaml");
  EXPECT_GE(r.errors[0].mark.line, 2);
}

TEST(ScenarioIo, MethodsAcceptNamesAndOptionMaps) {
  const LoadResult r = ParseScenarioText(
      "name: t\ncampaign:\n  methods:\n    - spot\n    - {name: super-1, options: {max_speed_mps: 1.5, "
      "backup: false, tag: x}}\n",
      "m.yaml");
  ASSERT_TRUE(r.ok()) << AllErrors(r);
  ASSERT_EQ(r.spec.campaign.methods.size(), 2u);
  const MethodSpec& m = r.spec.campaign.methods[1];
  EXPECT_EQ(m.name, "super-1");
  EXPECT_EQ(std::get<double>(m.options.at("max_speed_mps").value), 1.5);
  EXPECT_EQ(std::get<bool>(m.options.at("backup").value), false);
  EXPECT_EQ(std::get<std::string>(m.options.at("tag").value), "x");
  EXPECT_EQ(m.mark.line, 5);
}

TEST(ScenarioIo, QuotedNumberIsAStringNotANumber) {
  const LoadResult r = ParseScenarioText("name: t\ntime_limit_s: \"12\"\n", "q.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].key_path, "time_limit_s");
}

TEST(ScenarioIo, SuggestClosestFindsTyposOnly) {
  EXPECT_EQ(SuggestClosest("obstacels", {"obstacles", "vehicle"}), "obstacles");
  EXPECT_EQ(SuggestClosest("zzzzzzzz", {"obstacles", "vehicle"}), "");
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "abc"), 3);
}

}  // namespace
}  // namespace spot::scenario

namespace spot::scenario {
namespace {

TEST(ScenarioSweep, CartesianSweepExpandsInFileOrderWithTheValuesApplied) {
  const LoadResult r = ParseScenarioText(
      "name: t\nplanning: {z_min_m: 0.8}\ncampaign:\n  sweep:\n    planning.latency_s: [0.05, 0.2, 0.4]\n"
      "    tracker.velocity_sigma_mps: [0, 0.1]\n",
      "s.yaml");
  ASSERT_TRUE(r.ok()) << FormatDiagnostic(r.errors.front());
  const std::vector<SweepCell>& cells = r.spec.campaign.cells;
  ASSERT_EQ(cells.size(), 6u);
  const double lat[] = {0.05, 0.05, 0.2, 0.2, 0.4, 0.4};
  const double vel[] = {0.0, 0.1, 0.0, 0.1, 0.0, 0.1};
  for (std::size_t i = 0; i < cells.size(); ++i) {
    ASSERT_TRUE(cells[i].spec);
    EXPECT_DOUBLE_EQ(cells[i].spec->planning.latency_s, lat[i]) << cells[i].name;
    EXPECT_DOUBLE_EQ(cells[i].spec->tracker.velocity_sigma_mps, vel[i]) << cells[i].name;
    // Everything else is the file's.
    EXPECT_EQ(cells[i].spec->name, "t");
    EXPECT_DOUBLE_EQ(cells[i].spec->planning.z_min_m, 0.8);
    EXPECT_TRUE(cells[i].spec->campaign.cells.empty());
    ASSERT_EQ(cells[i].settings.size(), 2u);
  }
  EXPECT_EQ(cells[0].name, "planning.latency_s=0.05 tracker.velocity_sigma_mps=0");
  EXPECT_EQ(cells[5].name, "planning.latency_s=0.4 tracker.velocity_sigma_mps=0.1");
  // The file's own scenario is untouched by the sweep.
  EXPECT_DOUBLE_EQ(r.spec.planning.latency_s, PlanningSpec{}.latency_s);
}

TEST(ScenarioSweep, NamedCellsSetBundlesAndAnEmptyCellIsTheFileItself) {
  const LoadResult r = ParseScenarioText(
      "name: t\nobstacles: {speed_mps: [0.0, 0.5]}\ncampaign:\n  cells:\n    - {name: none}\n"
      "    - {name: noise, set: {tracker.position_sigma_m: 0.1, tracker.dropout_probability: 0.1}}\n"
      "    - {name: fast, set: {obstacles.speed_mps: [0.0, 1.0]}}\n",
      "c.yaml");
  ASSERT_TRUE(r.ok()) << FormatDiagnostic(r.errors.front());
  const std::vector<SweepCell>& cells = r.spec.campaign.cells;
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[0].name, "none");
  EXPECT_TRUE(cells[0].settings.empty());
  EXPECT_DOUBLE_EQ(cells[0].spec->tracker.position_sigma_m, 0.0);
  EXPECT_DOUBLE_EQ(cells[1].spec->tracker.position_sigma_m, 0.1);
  EXPECT_DOUBLE_EQ(cells[1].spec->tracker.dropout_probability, 0.1);
  EXPECT_DOUBLE_EQ(cells[1].spec->obstacles.speed_mps.hi, 0.5);
  EXPECT_DOUBLE_EQ(cells[2].spec->obstacles.speed_mps.hi, 1.0);
  EXPECT_DOUBLE_EQ(cells[2].spec->tracker.position_sigma_m, 0.0);
}

TEST(ScenarioSweep, EveryBadValueIsReportedAtItsOwnMark) {
  // Two bad values of one key, a cross-field conflict (z_min_m above z_max_m), an unknown key.
  const LoadResult r = ParseScenarioText(
      "name: t\ncampaign:\n  sweep:\n    planning.latency_s: [-1, 0.1, 11]\n", "b.yaml");
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0].mark.line, 4);
  EXPECT_EQ(r.errors[0].mark.column, 26);
  EXPECT_EQ(r.errors[1].mark.column, 35);
  EXPECT_TRUE(r.spec.campaign.cells.empty());
  const LoadResult z = ParseScenarioText("name: t\ncampaign:\n  sweep: {planning.z_min_m: [0.5, 4.0]}\n", "z.yaml");
  ASSERT_EQ(z.errors.size(), 1u);
  EXPECT_NE(z.errors[0].message.find("planning.z_min_m=4.0"), std::string::npos) << z.errors[0].message;
  const LoadResult k = ParseScenarioText("name: t\ncampaign:\n  sweep: {tracker.sigma: [0.1]}\n", "k.yaml");
  ASSERT_EQ(k.errors.size(), 1u);
  EXPECT_EQ(k.errors[0].mark.column, 11);
}

}  // namespace
}  // namespace spot::scenario

namespace spot::scenario {
namespace {

// The field table decides what the validator accepts: for every number and integer of a section,
// a value just outside its [lo, hi] is an error at `section.key`, and lo itself (or just above an
// open lo) is accepted unless a cross-field rule forbids it.
TEST(ScenarioFields, EveryTableRangeIsEnforcedByTheValidator) {
  int checked = 0;
  for (const FieldInfo& f : ScenarioFields()) {
    if (f.section.empty() || (f.type != FieldType::kNumber && f.type != FieldType::kInteger)) continue;
    auto errors_at = [&f](double v) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      const LoadResult r = ParseScenarioText("name: t\n" + f.section + ":\n  " + f.key + ": " + buf + "\n", "f.yaml");
      int n = 0;
      for (const Diagnostic& d : r.errors) n += d.key_path == f.path();
      return n;
    };
    const double below = f.type == FieldType::kInteger ? f.lo - 1 : f.lo - std::max(1e-6, std::abs(f.lo) * 1e-6);
    EXPECT_EQ(errors_at(f.open_lo ? f.lo : below), 1) << f.path();
    if (std::isfinite(f.hi)) {
      const double above = f.type == FieldType::kInteger ? f.hi + 1 : f.hi + std::max(1e-6, std::abs(f.hi) * 1e-6);
      EXPECT_EQ(errors_at(above), 1) << f.path();
    }
    ++checked;
  }
  EXPECT_GE(checked, 25);
}

TEST(ScenarioFields, KeysAndDefaultsComeFromTheSpec) {
  // Every field's default is the default ScenarioSpec's value, and every table key is accepted.
  const ScenarioSpec d;
  std::string yaml = "name: t\n";
  std::string section = "-";
  for (const FieldInfo& f : ScenarioFields()) {
    if (f.section.empty() || f.section == "arena") continue;
    if (f.section != section) yaml += f.section + ":\n", section = f.section;
    yaml += "  " + f.key + ": " + FieldText(f.get(d)) + "\n";
  }
  const LoadResult r = ParseScenarioText(yaml, "defaults.yaml");
  EXPECT_TRUE(r.ok()) << AllErrors(r) << yaml;
  for (const FieldInfo& f : ScenarioFields()) {
    if (f.key == "name") continue;
    EXPECT_EQ(FieldText(f.get(r.spec)), FieldText(f.get(d))) << f.path();
  }
}

}  // namespace
}  // namespace spot::scenario
