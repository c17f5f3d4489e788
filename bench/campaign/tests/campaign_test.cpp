// Library-level properties of the campaign runner: statistics against independent values, CSV
// round trips, shard partitions, error capture of a failing trial, table contents.
#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <stdexcept>

#include "spot/bench/number_text.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"
#include "spot/cli/registry_hooks.hpp"
#include "spot/core/rng.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/campaign/stats.hpp"
#include "spot/campaign/tables.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"

namespace spot::campaign {
namespace {

using bench::Outcome;
using bench::TrialRecord;

scenario::ScenarioSpec Smoke() {
  const scenario::LoadResult r = scenario::LoadScenarioFile(std::string(SPOT_SOURCE_DIR) + "/scenarios/smoke.yaml");
  EXPECT_TRUE(r.ok());
  return r.spec;
}

TEST(Wilson, MatchesIndependentlyComputedValues) {
  // Reference values from the closed form evaluated separately (Python, double precision).
  struct Case { int k, n; double lo, hi; };
  for (const Case& c : {Case{0, 50, 0.0, 0.0713475991}, Case{50, 50, 0.9286524009, 1.0},
                        Case{25, 50, 0.3664451432, 0.6335548568}, Case{46, 50, 0.8116175308, 0.9684504859},
                        Case{1, 10, 0.0178762131, 0.4041500268}}) {
    const Interval w = WilsonInterval(c.k, c.n);
    EXPECT_NEAR(w.lo, c.lo, 1e-9) << c.k << "/" << c.n;
    EXPECT_NEAR(w.hi, c.hi, 1e-9) << c.k << "/" << c.n;
  }
  const Interval none = WilsonInterval(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
}

TEST(Wilson, IntervalContainsTheEstimateAndShrinksWithN) {
  for (int n = 1; n <= 200; n += 7) {
    for (int k = 0; k <= n; ++k) {
      const Interval w = WilsonInterval(k, n);
      const double p = static_cast<double>(k) / n;
      EXPECT_LE(w.lo, p + 1e-12);
      EXPECT_GE(w.hi, p - 1e-12);
    }
  }
  EXPECT_LT(WilsonInterval(50, 100).hi - WilsonInterval(50, 100).lo,
            WilsonInterval(5, 10).hi - WilsonInterval(5, 10).lo);
}

TEST(Stats, MedianAndMeanOfSmallLists) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(Mean({1, 2, 3, 6}), 3.0);
  EXPECT_DOUBLE_EQ(Median({}), 0.0);
}

TrialRecord Sample() {
  TrialRecord r;
  r.scenario = "paper";
  r.method = "spot";
  r.obstacles = 20;
  r.trial = 7;
  r.seed = 18446744073709551615ULL;
  r.outcome = Outcome::kCollision;
  r.collision_with = bench::CollisionWith::kStatic;
  r.path_length_m = 12.3456789;
  r.flight_time_s = 30.5;
  r.replans = 4;
  r.backups = 1;
  r.min_clearance_m = -0.0000001;
  r.plan_calls = 99;
  r.plan_ms_median = 12.25;
  r.plan_ms_max = 80.5;
  r.wall_s = 3.25;
  r.message = "hit \"cylinder\" 3, then\nfell";
  return r;
}

TEST(Csv, RowRoundTripsAndIsOneLine) {
  const TrialRecord r = Sample();
  const std::string row = FormatTrialRow(r);
  EXPECT_EQ(std::count(row.begin(), row.end(), '\n'), 1);
  EXPECT_EQ(row.back(), '\n');
  TrialRecord back;
  std::string e;
  ASSERT_TRUE(ParseTrialRow(row.substr(0, row.size() - 1), &back, &e)) << e;
  EXPECT_EQ(FormatTrialRow(back), row);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.message, "hit \"cylinder\" 3, then fell");
  EXPECT_NE(row.find(",0.000000,"), std::string::npos) << "negative zero must print as 0: " << row;
}

TEST(Csv, NamesAreBareUnlessTheyNeedQuotesAndEveryParsedRowPrintsBackStably) {
  TrialRecord r = Sample();
  EXPECT_EQ(FormatTrialRow(r).rfind("paper,spot,20,7,", 0), 0u) << "plain names are written bare";
  // A row from elsewhere may carry quoted names (the benchmark's own are plain): they print back
  // quoted, and the printed row parses to the same names and prints the same again.
  for (const std::string& name : {std::string("a,b"), std::string("say \"hi\""), std::string("x\ry")}) {
    r.scenario = name;
    r.method = "m," + name;
    const std::string row = FormatTrialRow(r);
    TrialRecord back;
    std::string e;
    ASSERT_TRUE(ParseTrialRow(row.substr(0, row.size() - 1), &back, &e)) << row << e;
    const std::string flat = name == "x\ry" ? "x y" : name;  // a line end inside becomes a space
    EXPECT_EQ(back.scenario, flat);
    EXPECT_EQ(back.method, "m," + flat);
    EXPECT_EQ(back.obstacles, r.obstacles);
    EXPECT_EQ(back.seed, r.seed);
    TrialRecord again;
    const std::string row2 = FormatTrialRow(back);
    ASSERT_TRUE(ParseTrialRow(row2.substr(0, row2.size() - 1), &again, &e)) << row2 << e;
    EXPECT_EQ(FormatTrialRow(again), row2);
  }
}

TEST(Csv, HeaderHasTheSchemaColumnsInOrder) {
  EXPECT_EQ(TrialCsvHeader(),
            "scenario,method,obstacles,trial,seed,outcome,collision_with,path_length_m,flight_time_s,replans,"
            "backups,min_clearance_m,plan_calls,plan_ms_median,plan_ms_max,wall_s,message,max_speed_mps,"
            "max_accel_mps2,cell,failure_cause,max_tracking_error_m,rms_tracking_error_m\n");
}

TEST(Csv, NewColumnsRoundTripAndFirstSchemaFilesStillRead) {
  TrialRecord r = Sample();
  r.outcome = Outcome::kOutOfBounds;
  r.max_speed_mps = 1.234567;
  r.max_accel_mps2 = 2.5;
  r.cell = "planning.latency_s=0.2 tracker.velocity_sigma_mps=0.1";
  TrialRecord back;
  std::string e;
  const std::string row = FormatTrialRow(r);
  ASSERT_TRUE(ParseTrialRow(row.substr(0, row.size() - 1), &back, &e)) << e;
  EXPECT_EQ(back.outcome, Outcome::kOutOfBounds);
  EXPECT_DOUBLE_EQ(back.max_speed_mps, 1.234567);
  EXPECT_DOUBLE_EQ(back.max_accel_mps2, 2.5);
  EXPECT_EQ(back.cell, r.cell);
  // A file of the first schema (17 columns) reads with the new columns at their defaults.
  const std::string path = ::testing::TempDir() + "/first_schema_trials.csv";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("scenario,method,obstacles,trial,seed,outcome,collision_with,path_length_m,flight_time_s,replans,"
               "backups,min_clearance_m,plan_calls,plan_ms_median,plan_ms_max,wall_s,message\n"
               "paper,spot,10,0,42,success,none,16.5,20.1,1,0,0.4,100,1.0,2.0,3.0,\"\"\n", f);
    std::fclose(f);
  }
  std::vector<TrialRecord> rows;
  ASSERT_TRUE(ReadTrialsCsv(path, &rows, &e)) << e;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].seed, 42u);
  EXPECT_EQ(rows[0].max_speed_mps, 0.0);
  EXPECT_TRUE(rows[0].cell.empty());
  // A row of neither width is malformed.
  EXPECT_FALSE(ParseTrialRow("paper,spot,10,0,42,success,none,16.5,20.1,1,0,0.4,100,1.0,2.0,3.0,\"\",1.0", &back, &e));
}

TEST(Csv, FailureCauseAndTrackingErrorsRoundTripAndSecondSchemaRowsStillRead) {
  TrialRecord r = Sample();
  r.outcome = Outcome::kCollision;
  r.failure_cause = bench::FailureCause::kPrediction;
  r.max_tracking_error_m = 0.071234;
  r.rms_tracking_error_m = 0.021;
  TrialRecord back;
  std::string e;
  std::string row = FormatTrialRow(r);
  row.pop_back();
  ASSERT_TRUE(ParseTrialRow(row, &back, &e)) << e;
  EXPECT_EQ(back.failure_cause, bench::FailureCause::kPrediction);
  EXPECT_DOUBLE_EQ(back.max_tracking_error_m, 0.071234);
  EXPECT_DOUBLE_EQ(back.rms_tracking_error_m, 0.021);
  // The same row without the three new columns (a file of the second schema, 20 columns): a
  // timeout's cause follows from its outcome, a collision's stays unattributed.
  const std::string second = row.substr(0, row.rfind(',', row.rfind(',', row.rfind(',') - 1) - 1));
  ASSERT_TRUE(ParseTrialRow(second, &back, &e)) << e;
  EXPECT_EQ(back.failure_cause, bench::FailureCause::kNone);
  EXPECT_EQ(back.max_tracking_error_m, 0.0);
  r.outcome = Outcome::kTimeout;
  r.failure_cause = bench::FailureCause::kNone;
  row = FormatTrialRow(r);
  row.pop_back();
  EXPECT_NE(row.find(",deadlock,"), std::string::npos) << row;  // the row states its implied cause
  ASSERT_TRUE(ParseTrialRow(row.substr(0, row.rfind(',', row.rfind(',', row.rfind(',') - 1) - 1)), &back, &e)) << e;
  EXPECT_EQ(back.failure_cause, bench::FailureCause::kDeadlock);
  // A whole file of the second schema (the committed result folders) reads.
  const std::string path = ::testing::TempDir() + "/second_schema_trials.csv";
  {
    std::string header = TrialCsvHeader();
    header = header.substr(0, header.find(",failure_cause")) + "\n";
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs((header + second + "\n").c_str(), f);
    std::fclose(f);
  }
  std::vector<TrialRecord> rows;
  ASSERT_TRUE(ReadTrialsCsv(path, &rows, &e)) << e;
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].outcome, Outcome::kCollision);
  EXPECT_EQ(rows[0].failure_cause, bench::FailureCause::kNone);
  // An unknown cause is malformed.
  const std::string bad = row.substr(0, row.find(",deadlock,")) + ",bogus," + row.substr(row.find(",deadlock,") + 10);
  EXPECT_FALSE(ParseTrialRow(bad, &back, &e));
}

TEST(Csv, TornLastLineIsSkippedAndReported) {
  const std::string path = ::testing::TempDir() + "/torn_trials.csv";
  const std::string row = FormatTrialRow(Sample());
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs((TrialCsvHeader() + row + row.substr(0, 25)).c_str(), f);
    std::fclose(f);
  }
  std::vector<TrialRecord> rows;
  std::string e;
  long torn = 0;
  ASSERT_TRUE(ReadTrialsCsv(path, &rows, &e, &torn)) << e;
  EXPECT_EQ(rows.size(), 1u);
  EXPECT_EQ(torn, 25);
}

TEST(Shard, ShardsPartitionTheCampaignExactlyOnce) {
  scenario::ScenarioSpec spec = Smoke();
  spec.campaign.methods = {{"a", {}, {}}, {"b", {}, {}}, {"c", {}, {}}};
  const std::vector<PlannedTrial> all = PlanCampaign(spec);
  ASSERT_EQ(all.size(), 3u * spec.obstacles.counts.size() * static_cast<std::size_t>(spec.campaign.trials));
  for (int n = 1; n <= 5; ++n) {
    std::multiset<std::size_t> seen;
    for (int i = 0; i < n; ++i) {
      for (const PlannedTrial& t : SelectShard(all, Shard{i, n})) seen.insert(t.index);
    }
    EXPECT_EQ(seen.size(), all.size());
    for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(seen.count(i), 1u);
  }
}

TEST(Shard, ParseRejectsIndexNotBelowCount) {
  Shard s;
  std::string e;
  EXPECT_TRUE(ParseShard("1/4", &s, &e));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 4);
  EXPECT_FALSE(ParseShard("3/2", &s, &e));
  EXPECT_NE(e.find("below"), std::string::npos);
  EXPECT_FALSE(ParseShard("0/0", &s, &e));
  EXPECT_FALSE(ParseShard("-1/2", &s, &e));
  EXPECT_FALSE(ParseShard("2", &s, &e));
}

TEST(Plan, EveryMethodMeetsTheSameSeeds) {
  scenario::ScenarioSpec spec = Smoke();
  spec.campaign.methods = {{"a", {}, {}}, {"b", {}, {}}};
  const std::vector<PlannedTrial> all = PlanCampaign(spec);
  const std::size_t half = all.size() / 2;
  for (std::size_t i = 0; i < half; ++i) {
    EXPECT_EQ(all[i].seed, all[i + half].seed);
    EXPECT_EQ(all[i].seed, scenario::TrialSeed(spec.campaign.seed, spec.name, all[i].obstacles, all[i].trial));
  }
}

TEST(RunOneTrial, ThrowAndNanBecomeErrorRecordsWithTheirMessage) {
  const scenario::ScenarioSpec spec = Smoke();
  PlannedTrial t;
  t.method.name = "m";
  t.obstacles = 5;
  t.trial = 1;
  t.seed = 99;
  const TrialRecord thrown = RunOneTrial(spec, t, [](const bench::TrialConfig&) -> TrialRecord {
    throw std::runtime_error("boom");
  }, "", 0);
  EXPECT_EQ(thrown.outcome, Outcome::kError);
  EXPECT_EQ(thrown.message, "exception: boom");
  EXPECT_EQ(thrown.method, "m");
  EXPECT_EQ(thrown.seed, 99u);
  const TrialRecord nan = RunOneTrial(spec, t, [](const bench::TrialConfig& c) {
    TrialRecord r;
    r.outcome = Outcome::kSuccess;
    r.path_length_m = std::nan("");
    EXPECT_EQ(c.world.cylinders.size(), 5u);
    return r;
  }, "", 0);
  EXPECT_EQ(nan.outcome, Outcome::kError);
  EXPECT_NE(nan.message.find("non-finite"), std::string::npos);
  EXPECT_EQ(nan.path_length_m, 0.0);
}

// The tables' labels, paper rows and paper numbers as the program sets them: from the built-in
// methods' descriptors.
void UseBuiltinLabels() {
  static const loop::MethodRegistry registry = loop::BuiltinMethods();
  cli::CliHooks hooks;
  cli::UseRegistry(registry, &hooks);
}

TEST(Tables, CellsShowRateIntervalAndNInThePaperOrder) {
  UseBuiltinLabels();
  std::vector<TrialRecord> rows;
  auto add = [&](const std::string& m, int obstacles, int n_success, int n) {
    for (int i = 0; i < n; ++i) {
      TrialRecord r;
      r.scenario = "paper";
      r.method = m;
      r.obstacles = obstacles;
      r.trial = i;
      r.outcome = i < n_success ? Outcome::kSuccess : Outcome::kTimeout;
      r.path_length_m = 10.0 + i;
      r.flight_time_s = 20.0;
      rows.push_back(r);
    }
  };
  add("straight", 10, 10, 50);
  add("super-1", 10, 0, 50);
  add("spot", 10, 25, 50);
  const std::string md = RenderTables(rows, TableFormat::kMarkdown);
  EXPECT_NE(md.find("| SPOT | 50.0 [36.6, 63.4] n=50 (paper 100.0) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| SUPER 1 m/s | 0.0 [0.0, 7.1] n=50 (paper 52.2) |"), std::string::npos) << md;
  EXPECT_LT(md.find("| SPOT |"), md.find("| SUPER 1 m/s |"));
  EXPECT_LT(md.find("| SUPER 1 m/s |"), md.find("| straight |"));
  // Table II over the 25 successes: lengths 10..34, mean 22, median 22.
  EXPECT_NE(md.find("| SPOT | 10 | 25 | 22.00 / 22.00 |"), std::string::npos) << md;
  const std::string tex = RenderTables(rows, TableFormat::kLatex);
  EXPECT_NE(tex.find("\\toprule"), std::string::npos);
  EXPECT_NE(tex.find("\\bottomrule"), std::string::npos);
  const std::string csv = RenderTables(rows, TableFormat::kCsv);
  EXPECT_NE(csv.find("I,spot,10,success_pct,50,50"), std::string::npos) << csv;
  EXPECT_NE(csv.find("failures,super-1,10,timeout,50,50"), std::string::npos) << csv;
}

TEST(Tables, PaperNumbersAppearOnlyBesideThePaperScenario) {
  UseBuiltinLabels();
  std::vector<TrialRecord> rows;
  for (int i = 0; i < 4; ++i) {
    TrialRecord r;
    r.scenario = "static-forest";
    r.method = "spot";
    r.obstacles = 10;
    r.trial = i;
    r.outcome = Outcome::kSuccess;
    r.path_length_m = 16.0;
    r.flight_time_s = 20.0;
    rows.push_back(r);
  }
  const std::string md = RenderTables(rows, TableFormat::kMarkdown);
  EXPECT_NE(md.find("| SPOT | 100.0 ["), std::string::npos) << md;
  EXPECT_EQ(md.find("(paper "), std::string::npos) << md;
  EXPECT_EQ(md.find("16.77, 3, 0, 19.13"), std::string::npos) << md;
  EXPECT_EQ(RenderTables(rows, TableFormat::kCsv).find("paper_success_pct"), std::string::npos);
  rows[0].scenario = rows[1].scenario = rows[2].scenario = rows[3].scenario = "paper";
  EXPECT_NE(RenderTables(rows, TableFormat::kMarkdown).find("(paper 100.0)"), std::string::npos);
}

TEST(Tables, MethodOrderFollowsThePaper) {
  UseBuiltinLabels();
  EXPECT_EQ(OrderMethods({"straight", "super-1", "sogm", "spot", "super-5", "spot-nobackup"}),
            (std::vector<std::string>{"spot", "spot-nobackup", "sogm", "super-5", "super-1", "straight"}));
}

TEST(NumberText, ShortestFormOfRandomDoublesRoundTripsBitForBit) {
  Rng rng(12);
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    // Every bit pattern: subnormals, huge and tiny exponents, both signs.
    const std::uint64_t bits = rng.next_u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = bench::ShortestText(v);
    double back = 0;
    ASSERT_TRUE(bench::ParseDouble(text, &back)) << text;
    std::uint64_t back_bits;
    std::memcpy(&back_bits, &back, sizeof back);
    ASSERT_EQ(back_bits, bits) << text;
    ++checked;
  }
  EXPECT_GT(checked, 199000);
  for (const double v : {0.1, 1e-300, 123456.0, -2.5}) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    EXPECT_LE(bench::ShortestText(v).size(), std::strlen(buf)) << v;
  }
  EXPECT_EQ(bench::ShortestText(0.1), "0.1");
}

TEST(NumberText, FixedMatchesPrintfInTheCLocaleAndIgnoresTheGlobalLocale) {
  Rng rng(3);
  for (int i = 0; i < 20000; ++i) {
    const double v = rng.uniform(-1e6, 1e6) * std::pow(10.0, rng.uniform(-8, 2));
    char buf[512];
    std::snprintf(buf, sizeof buf, "%.6f", v);
    std::string expected = buf;
    if (expected[0] == '-' && expected.find_first_not_of("-0.") == std::string::npos) expected.erase(0, 1);
    ASSERT_EQ(bench::FixedText(v, 6), expected) << v;
    double back = 0;
    ASSERT_TRUE(bench::ParseDouble(expected, &back));
    EXPECT_NEAR(back, v, 5e-7 * (1 + std::abs(v)));
  }
  EXPECT_EQ(bench::FixedText(-1e-9, 6), "0.000000");
  // A locale with a decimal comma (when installed) changes printf and strtod, not these.
  if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8")) {
    EXPECT_EQ(bench::FixedText(3.5, 3), "3.500");
    double v = 0;
    EXPECT_TRUE(bench::ParseDouble("3.5", &v));
    EXPECT_EQ(v, 3.5);
    std::setlocale(LC_NUMERIC, "C");
  }
}

TEST(NumberText, ParsersRefuseWhatTheWritersNeverWrite) {
  double d = 0;
  int i = 0;
  std::uint64_t u = 0;
  for (const char* bad : {"", " 1", "+1", "1,5", "1e", "1.5x", "0x10"}) EXPECT_FALSE(bench::ParseDouble(bad, &d)) << bad;
  EXPECT_TRUE(bench::ParseDouble("inf", &d));
  EXPECT_TRUE(std::isinf(d));
  EXPECT_FALSE(bench::ParseInt("2147483648", &i));
  EXPECT_FALSE(bench::ParseU64("-1", &u));
  EXPECT_FALSE(bench::ParseU64("18446744073709551616", &u));
  EXPECT_TRUE(bench::ParseU64("18446744073709551615", &u));
  EXPECT_EQ(u, 18446744073709551615ULL);
}

TEST(Csv, NumbersInARowRoundTripThroughFromChars) {
  Rng rng(5);
  for (int k = 0; k < 2000; ++k) {
    bench::TrialRecord r;
    r.scenario = "s";
    r.method = "m";
    r.seed = rng.next_u64();
    r.outcome = bench::Outcome::kSuccess;
    r.path_length_m = rng.uniform(0, 1e4);
    r.flight_time_s = rng.uniform(0, 1e3);
    r.min_clearance_m = rng.uniform(-1, 10);
    const std::string row = FormatTrialRow(r);
    bench::TrialRecord back;
    std::string e;
    ASSERT_TRUE(ParseTrialRow(row.substr(0, row.size() - 1), &back, &e)) << e;
    EXPECT_EQ(back.seed, r.seed);
    EXPECT_EQ(FormatTrialRow(back), row);  // 6 decimals: printing the parsed value gives the same text
  }
}

TEST(Meta, NanAndInfinityBecomeNullAndTheTextIsJson) {
  const scenario::ScenarioSpec spec = Smoke();
  PreparedCampaign p;
  p.spec = &spec;
  p.watchdog_s = std::nan("");
  RunSummary s;
  s.wall_s = std::numeric_limits<double>::infinity();
  const std::string j = MetaJson(p, "2026-01-01T00:00:00Z", "", &s);
  EXPECT_NE(j.find("\"watchdog_s\": null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"wall_s\": null"), std::string::npos);
  EXPECT_EQ(j.find("nan"), std::string::npos);
  EXPECT_EQ(j.find("inf"), std::string::npos);
  DecisiveConfig c;
  std::string e;
  EXPECT_TRUE(DecisiveConfigFromMeta(j, &c, &e)) << e;
  EXPECT_TRUE(ConfigDifferences(c, DecisiveConfigOf(spec)).empty());
}

// A meta.json written before a scenario field existed lacks its key: it compares as the field's
// default (a new field's default keeps the old behaviour), and as a difference otherwise; a
// missing non-scenario key (the seed) is always a difference.
TEST(Meta, AScenarioKeyAnOlderFileLacksComparesAsItsDefault) {
  scenario::ScenarioSpec spec = Smoke();
  const DecisiveConfig now = DecisiveConfigOf(spec);
  const std::string key = "scenario.tracker.dropout_probability";
  ASSERT_EQ(now.world.count(key), 1u);
  DecisiveConfig older = now;
  older.world.erase(key);
  EXPECT_TRUE(ConfigDifferences(older, now).empty());
  EXPECT_TRUE(ConfigDifferences(now, older).empty());
  spec.tracker.dropout_probability = 0.2;  // not the default: the older file flew another world
  const std::vector<std::string> d = ConfigDifferences(older, DecisiveConfigOf(spec));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.front(), key);
  DecisiveConfig no_seed = now;
  ASSERT_EQ(no_seed.world.count("campaign.seed"), 1u);
  no_seed.world.erase("campaign.seed");
  EXPECT_EQ(ConfigDifferences(no_seed, now), std::vector<std::string>{"campaign.seed"});
}

}  // namespace
}  // namespace spot::campaign
