// Scenario parsing and validation: shipped files are valid; bad files report every error with
// its line and column.
#include <gtest/gtest.h>

#include <string>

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
  const std::vector<std::string> names = PaperMethodNames();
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
