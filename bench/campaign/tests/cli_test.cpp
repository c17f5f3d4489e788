// End-to-end properties of spotsim, run as a real process: bad input is rejected with its
// position and exit 2 before anything is written; crashes become error rows; kill + resume,
// --jobs and --shard + merge all give the same trials.csv as one uninterrupted run.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cli_harness.hpp"
#include "spot/campaign/csv.hpp"
#include "spot/core/rng.hpp"

namespace {

std::vector<std::string> MalformedFiles() {
  std::vector<std::string> files;
  const std::string dir = std::string(SPOT_CAMPAIGN_TEST_DIR) + "/malformed";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return files;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".yaml") files.push_back(dir + "/" + n);
  }
  ::closedir(d);
  std::sort(files.begin(), files.end());
  return files;
}

TEST(SpotsimInput, EveryMalformedFileIsRejectedAtItsLineAndColumnWithNothingWritten) {
  const std::vector<std::string> files = MalformedFiles();
  ASSERT_GE(files.size(), 15u);
  const std::string tmp = TempDir("malformed");
  int i = 0;
  for (const std::string& f : files) {
    // First line: "# expect: LINE:COL TEXT" -> stderr must contain "FILE:LINE:COL: error: TEXT".
    std::istringstream first(ReadFile(f));
    std::string line;
    std::getline(first, line);
    ASSERT_EQ(line.rfind("# expect: ", 0), 0u) << f;
    const std::string rest = line.substr(10);
    const std::size_t sp = rest.find(' ');
    const std::string expected = f + ":" + rest.substr(0, sp) + ": error: " + rest.substr(sp + 1);
    const std::string out = tmp + "/out" + std::to_string(i++);
    const Result r = RunTool(kSpotsim, {"run", "--scenario", f, "--out", out, "--progress", "never"});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << "expected: " << expected << "\ngot:\n" << r.err;
    EXPECT_FALSE(Exists(out)) << f << ": the output folder was created";
    const Result v = RunTool(kSpotsim, {"validate", f});
    EXPECT_EQ(v.exit_code, 2) << f;
    EXPECT_NE(v.err.find(expected), std::string::npos) << v.err;
  }
}

TEST(SpotsimInput, BadFlagsExitTwoBeforeAnythingIsWritten) {
  const std::string tmp = TempDir("flags");
  const std::string smoke = SourceFile("scenarios/smoke.yaml");
  const std::vector<std::vector<std::string>> cases = {
      {"--shard", "3/2"},       {"--shard", "1"},          {"--shard", "0/0"},    {"--jobs", "0"},
      {"--jobs", "two"},        {"--trials", "abc"},       {"--trials", "0"},     {"--progress", "sometimes"},
      {"--obstacles", "5,x"},   {"--obstacles", "5,5"},    {"--method", "spott"}, {"--seed", "1.5"},
      {"--watchdog-s", "soon"}, {"--jbos", "2"}};
  int i = 0;
  for (const auto& c : cases) {
    const std::string out = tmp + "/out" + std::to_string(i++);
    std::vector<std::string> args = {"run", "--scenario", smoke, "--out", out, "--progress", "never"};
    args.insert(args.end(), c.begin(), c.end());
    const Result r = RunTool(kSpotsim, args);
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << "\n" << r.err;
    EXPECT_NE(r.err.find("spotsim: error: "), std::string::npos) << c[0] << "\n" << r.err;
    EXPECT_FALSE(Exists(out)) << c[0] << " " << c[1];
  }
  const Result missing = RunTool(kSpotsim, {"run", "--out", tmp + "/x"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--scenario"), std::string::npos);
  EXPECT_FALSE(Exists(tmp + "/x"));
}

TEST(SpotsimInput, ShippedScenariosValidate) {
  const Result smoke = RunTool(kSpotsim, {"validate", SourceFile("scenarios/smoke.yaml")});
  EXPECT_EQ(smoke.exit_code, 0) << smoke.err;
  EXPECT_NE(smoke.out.find("smoke.yaml: ok (scenario 'smoke', 12 trials)"), std::string::npos) << smoke.out;
  // Every method the shipped files name is registered: each file must validate cleanly.
  for (const char* f : {"scenarios/paper.yaml", "scenarios/pedestrians.yaml", "scenarios/static-forest.yaml"}) {
    const Result r = RunTool(kSpotsim, {"validate", SourceFile(f)});
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.err;
    EXPECT_NE(r.out.find(": ok (scenario"), std::string::npos) << r.out;
  }
}

// A small campaign file for the fake binary.
std::string WriteScenario(const std::string& dir, const std::string& methods, int trials) {
  const std::string path = dir + "/campaign.yaml";
  std::ofstream f(path);
  f << "name: fakecamp\ntime_limit_s: 20\nobstacles:\n  counts: [0, 5, 10]\ncampaign:\n  methods: " << methods
    << "\n  trials: " << trials << "\n  seed: 3\n";
  return path;
}

TEST(SpotsimRun, CrashThrowNanAndHangBecomeErrorRowsAndTheCampaignCompletes) {
  const std::string tmp = TempDir("errors");
  const std::string sc = WriteScenario(tmp, "[straight, crash, throw, nan, hang]", 2);
  const Result r = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/out", "--jobs", "2", "--obstacles", "5",
                                   "--watchdog-s", "1", "--progress", "never"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(spot::campaign::ReadTrialsCsv(tmp + "/out/trials.csv", &rows, &e)) << e;
  ASSERT_EQ(rows.size(), 10u);
  for (const auto& row : rows) {
    if (row.method == "straight") {
      EXPECT_NE(row.outcome, spot::bench::Outcome::kError) << row.message;
      continue;
    }
    EXPECT_EQ(row.outcome, spot::bench::Outcome::kError) << row.method;
    const std::string want = row.method == "crash"   ? "killed by signal 11"
                             : row.method == "throw" ? "exception: planner exploded"
                             : row.method == "nan"   ? "non-finite value in the trial record (path_length_m)"
                                                     : "watchdog";
    EXPECT_NE(row.message.find(want), std::string::npos) << row.method << ": " << row.message;
  }
}

TEST(SpotsimRun, JobsOneAndJobsTwoGiveTheSameRows) {
  const std::string tmp = TempDir("jobs");
  const std::string sc = WriteScenario(tmp, "[straight, fake]", 5);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/j1", "--jobs", "1", "--progress", "never"}).exit_code, 0);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/j2", "--jobs", "2", "--progress", "never"}).exit_code, 0);
  const std::string a = Canonical(tmp + "/j1");
  EXPECT_EQ(CountRows(a), 30);
  EXPECT_EQ(a, Canonical(tmp + "/j2"));
  // After a complete run the file itself is in canonical order (sorted by method, obstacles, trial).
  EXPECT_EQ(ReadFile(tmp + "/j1/trials.csv").substr(spot::campaign::TrialCsvHeader().size(), 18),
            "fakecamp,fake,0,0,");
  const std::string meta = ReadFile(tmp + "/j2/meta.json");
  for (const char* key : {"\"git_revision\"", "\"compiler\"", "\"host\"", "\"start_utc\"", "\"end_utc\"", "\"trial_seeds\"",
                          "\"jobs\": 2"}) {
    EXPECT_NE(meta.find(key), std::string::npos) << key;
  }
}

TEST(SpotsimRun, SigkillAtRandomMomentsThenResumeGivesTheUninterruptedRows) {
  const std::string tmp = TempDir("kill");
  const std::string sc = WriteScenario(tmp, "[straight, fake]", 6);
  const std::string env = "FAKE_SLEEP_MS=12";
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/ref", "--jobs", "2", "--progress", "never"}, env)
                .exit_code, 0);
  const std::string reference = Canonical(tmp + "/ref");
  ASSERT_EQ(CountRows(reference), 36);
  spot::Rng rng(2024);
  for (int round = 0; round < 2; ++round) {
    const std::string out = tmp + "/k" + std::to_string(round);
    bool first = true;
    for (int kill = 0; kill < 4; ++kill) {
      std::vector<std::string> args = {"run", "--scenario", sc, "--out", out, "--jobs", "2", "--progress", "never"};
      if (!first) args.push_back("--resume");
      first = false;
      const std::string log = tmp + "/log" + std::to_string(round) + "_" + std::to_string(kill);
      const pid_t pid = Spawn(kFake, args, log, env);
      ::usleep(static_cast<useconds_t>(rng.uniform(5e3, 120e3)));
      ::kill(pid, SIGKILL);
      Wait(pid, log);
    }
    const Result fin = RunTool(kFake, {"run", "--scenario", sc, "--out", out, "--jobs", "2", "--resume",
                                       "--progress", "never"}, env);
    ASSERT_EQ(fin.exit_code, 0) << fin.err;
    EXPECT_EQ(Canonical(out), reference) << "round " << round;
  }
}

TEST(SpotsimRun, FourShardsMergedEqualTheFullRunAndDuplicatesAreRejected) {
  const std::string tmp = TempDir("shards");
  const std::string sc = WriteScenario(tmp, "[straight, fake]", 5);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/full", "--progress", "never"}).exit_code, 0);
  std::vector<std::string> merge_args = {"merge"};
  for (int i = 0; i < 4; ++i) {
    const std::string out = tmp + "/s" + std::to_string(i);
    ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", out, "--shard", std::to_string(i) + "/4", "--progress",
                              "never"}).exit_code, 0);
    merge_args.push_back(out);
  }
  std::vector<std::string> dup = merge_args;
  merge_args.insert(merge_args.end(), {"--out", tmp + "/merged"});
  const Result m = RunTool(kFake, merge_args);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(Canonical(tmp + "/merged"), Canonical(tmp + "/full"));
  dup.push_back(tmp + "/s1");
  dup.insert(dup.end(), {"--out", tmp + "/dup"});
  const Result d = RunTool(kFake, dup);
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("duplicate"), std::string::npos) << d.err;
  EXPECT_FALSE(Exists(tmp + "/dup/trials.csv"));
}

TEST(SpotsimRun, ExistingResultsWithoutResumeAreRefusedAndUntouched) {
  const std::string tmp = TempDir("exists");
  const std::string sc = WriteScenario(tmp, "[straight]", 2);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/o", "--progress", "never"}).exit_code, 0);
  const std::string before = ReadFile(tmp + "/o/trials.csv");
  const Result r = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/o", "--progress", "never"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--resume"), std::string::npos);
  EXPECT_EQ(ReadFile(tmp + "/o/trials.csv"), before);
  // A resume with another seed would mix campaigns: refused.
  const Result s = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/o", "--resume", "--seed", "4"});
  EXPECT_EQ(s.exit_code, 2) << s.err;
  EXPECT_EQ(ReadFile(tmp + "/o/trials.csv"), before);
}

TEST(SpotsimRun, TraceWritesOneFilePerTrialAndTableReadsTheFolder) {
  const std::string tmp = TempDir("trace");
  const std::string sc = WriteScenario(tmp, "[fake]", 2);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/o", "--trace", "--obstacles", "5", "--progress",
                            "never"}).exit_code, 0);
  EXPECT_TRUE(Exists(tmp + "/o/traces/fake-5-0.jsonl"));
  EXPECT_TRUE(Exists(tmp + "/o/traces/fake-5-1.jsonl"));
  const Result t = RunTool(kFake, {"table", tmp + "/o"});
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("## Table I"), std::string::npos);
  EXPECT_NE(t.out.find("n=2"), std::string::npos) << t.out;
  const Result bad = RunTool(kFake, {"table", tmp + "/o", "--format", "xls"});
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(SpotsimRealLoop, SmokeJobsOneTwoAndFourShardsMergedGiveTheSameRows) {
  const std::string tmp = TempDir("real");
  const std::string smoke = SourceFile("scenarios/smoke.yaml");
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", smoke, "--out", tmp + "/j1", "--progress", "never"}).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", smoke, "--out", tmp + "/j2", "--jobs", "2", "--progress", "never"})
                .exit_code, 0);
  const std::string reference = Canonical(tmp + "/j1");
  EXPECT_EQ(CountRows(reference), 12);
  EXPECT_EQ(Canonical(tmp + "/j2"), reference);
  std::vector<std::string> merge_args = {"merge"};
  for (int i = 0; i < 4; ++i) {
    const std::string out = tmp + "/s" + std::to_string(i);
    ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", smoke, "--out", out, "--shard", std::to_string(i) + "/4",
                                 "--jobs", "2", "--progress", "never"}).exit_code, 0);
    merge_args.push_back(out);
  }
  merge_args.insert(merge_args.end(), {"--out", tmp + "/merged"});
  ASSERT_EQ(RunTool(kSpotsim, merge_args).exit_code, 0);
  EXPECT_EQ(Canonical(tmp + "/merged"), reference);
}

TEST(SpotsimRealLoop, SmokeKilledAtRandomMomentsThenResumedGivesTheUninterruptedRows) {
  const std::string tmp = TempDir("realkill");
  const std::string smoke = SourceFile("scenarios/smoke.yaml");
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", smoke, "--out", tmp + "/ref", "--jobs", "2", "--progress", "never"})
                .exit_code, 0);
  const std::string reference = Canonical(tmp + "/ref");
  spot::Rng rng(77);
  const std::string out = tmp + "/k";
  for (int kill = 0; kill < 3; ++kill) {
    std::vector<std::string> args = {"run", "--scenario", smoke, "--out", out, "--jobs", "2", "--progress", "never"};
    if (kill > 0) args.push_back("--resume");
    const std::string log = tmp + "/log" + std::to_string(kill);
    const pid_t pid = Spawn(kSpotsim, args, log);
    ::usleep(static_cast<useconds_t>(rng.uniform(50e3, 700e3)));
    ::kill(pid, SIGKILL);
    Wait(pid, log);
  }
  const Result fin = RunTool(kSpotsim, {"run", "--scenario", smoke, "--out", out, "--jobs", "2", "--resume",
                                        "--progress", "never"});
  ASSERT_EQ(fin.exit_code, 0) << fin.err;
  EXPECT_EQ(Canonical(out), reference);
}

TEST(SpotsimRealLoop, SweepCellsHaveTheSameWorldsAndJobsOrShardsDoNotChangeTheRows) {
  const std::string tmp = TempDir("sweep");
  std::string text = ReadFile(SourceFile("scenarios/smoke.yaml"));
  const std::size_t at = text.find("campaign:");
  ASSERT_NE(at, std::string::npos);
  text = text.substr(0, at) +
         "campaign:\n  methods: [straight]\n  trials: 2\n  seed: 7\n  sweep:\n"
         "    planning.latency_s: [0.05, 0.4]\n    obstacles.speed_mps: [[0.0, 0.5], [0.0, 1.0]]\n";
  text.replace(text.find("counts: [0, 5, 10]"), 18, "counts: [5]");
  const std::string sc = tmp + "/sweep.yaml";
  { std::ofstream(sc) << text; }
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", sc, "--out", tmp + "/j1", "--progress", "never"}).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", sc, "--out", tmp + "/j2", "--jobs", "2", "--progress", "never"})
                .exit_code, 0);
  std::vector<std::string> merge = {"merge"};
  for (int i = 0; i < 3; ++i) {
    const std::string out = tmp + "/s" + std::to_string(i);
    ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", sc, "--out", out, "--shard", std::to_string(i) + "/3",
                                 "--progress", "never"}).exit_code, 0);
    merge.push_back(out);
  }
  merge.insert(merge.end(), {"--out", tmp + "/merged"});
  ASSERT_EQ(RunTool(kSpotsim, merge).exit_code, 0);
  const std::string reference = Canonical(tmp + "/j1");
  EXPECT_EQ(CountRows(reference), 8);  // 4 cells x 2 trials
  EXPECT_EQ(Canonical(tmp + "/j2"), reference);
  EXPECT_EQ(Canonical(tmp + "/merged"), reference);
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(spot::campaign::ReadTrialsCsv(tmp + "/j1/trials.csv", &rows, &e)) << e;
  std::map<int, std::set<std::uint64_t>> seeds;
  std::set<std::string> cells;
  for (const auto& r : rows) {
    seeds[r.trial].insert(r.seed);
    cells.insert(r.cell);
  }
  EXPECT_EQ(cells.size(), 4u);
  EXPECT_TRUE(cells.count("planning.latency_s=0.4 obstacles.speed_mps=[0.0,1.0]"));
  for (const auto& [trial, s] : seeds) EXPECT_EQ(s.size(), 1u) << "trial " << trial << " has a seed per cell";
  const Result t = RunTool(kSpotsim, {"table", tmp + "/j1"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("# Cell: planning.latency_s=0.05 obstacles.speed_mps=[0.0,0.5]"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("Flown max speed"), std::string::npos);
}

}  // namespace

// ---- Results are protected (issue 12): resume checks the configuration, meta.json keeps a history,
// merge checks that its inputs are one campaign.

int HistoryLength(const std::string& meta) {
  // Each history entry carries exactly one "trials_to_run" key.
  int n = 0;
  for (std::size_t p = meta.find("\"trials_to_run\""); p != std::string::npos; p = meta.find("\"trials_to_run\"", p + 1)) ++n;
  return n - 1;  // the `run` object has one too
}

// A real-loop scenario of `straight` trials (each a fraction of a second), with a method option.
std::string WriteStraightScenario(const std::string& dir, const std::string& file, double speed, int seed) {
  const std::string path = dir + "/" + file;
  std::ofstream f(path);
  f << "name: tinycamp\narena: {lo: [0, -4, 0], hi: [6, 4, 4]}\nstart: [0, 0, 1.5]\ngoal: [6, 0, 1.5]\n"
    << "time_limit_s: 15\nobstacles:\n  counts: [0, 2]\ncampaign:\n  methods: [{name: straight, options: {max_speed_mps: "
    << speed << "}}]\n  trials: 1\n  seed: " << seed << "\n";
  return path;
}

TEST(SpotsimResume, ChangedSeedOrMethodOptionIsRefusedWithExitTwoAndNothingWritten) {
  const std::string tmp = TempDir("refuse");
  const std::string sc = WriteStraightScenario(tmp, "a.yaml", 1.0, 1);
  const std::string out = tmp + "/o";
  ASSERT_EQ(RunTool(kSpotsim, {"run", "--scenario", sc, "--out", out, "--progress", "never"}).exit_code, 0);
  const std::string csv = ReadFile(out + "/trials.csv"), meta = ReadFile(out + "/meta.json");
  const Result seed = RunTool(kSpotsim, {"run", "--scenario", sc, "--out", out, "--resume", "--seed", "2", "--trials", "2"});
  EXPECT_EQ(seed.exit_code, 2) << seed.err;
  EXPECT_NE(seed.err.find("campaign.seed"), std::string::npos) << seed.err;
  const std::string faster = WriteStraightScenario(tmp, "b.yaml", 0.8, 1);
  const Result opt = RunTool(kSpotsim, {"run", "--scenario", faster, "--out", out, "--resume", "--trials", "2"});
  EXPECT_EQ(opt.exit_code, 2) << opt.err;
  EXPECT_NE(opt.err.find("campaign.methods.straight.options"), std::string::npos) << opt.err;
  EXPECT_EQ(ReadFile(out + "/trials.csv"), csv);
  EXPECT_EQ(ReadFile(out + "/meta.json"), meta);
  // --force-config takes the responsibility: it resumes.
  const Result forced =
      RunTool(kSpotsim, {"run", "--scenario", faster, "--out", out, "--resume", "--force-config", "--progress", "never"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
}

TEST(SpotsimResume, MoreTrialsAndAnotherCountExtendTheCampaignAndEachResumeAddsOneHistoryEntry) {
  const std::string tmp = TempDir("extend");
  const std::string sc = WriteScenario(tmp, "[straight, fake]", 2);
  const std::string out = tmp + "/o";
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", out, "--obstacles", "0,5", "--progress", "never"}).exit_code, 0);
  EXPECT_EQ(CountRows(Canonical(out)), 2 * 2 * 2);
  EXPECT_EQ(HistoryLength(ReadFile(out + "/meta.json")), 1);
  const Result more = RunTool(kFake, {"run", "--scenario", sc, "--out", out, "--obstacles", "0,5", "--trials", "3",
                                      "--resume", "--progress", "never"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_EQ(CountRows(Canonical(out)), 2 * 2 * 3);
  EXPECT_EQ(HistoryLength(ReadFile(out + "/meta.json")), 2);
  const Result count = RunTool(kFake, {"run", "--scenario", sc, "--out", out, "--obstacles", "0,5,10", "--trials", "3",
                                       "--resume", "--progress", "never"});
  ASSERT_EQ(count.exit_code, 0) << count.err;
  EXPECT_EQ(CountRows(Canonical(out)), 2 * 3 * 3);
  const std::string meta = ReadFile(out + "/meta.json");
  EXPECT_EQ(HistoryLength(meta), 3);
  EXPECT_NE(meta.find("\"binary_revision\""), std::string::npos);
  // The extended folder equals one run of the whole campaign.
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/whole", "--obstacles", "0,5,10", "--trials", "3",
                            "--progress", "never"}).exit_code, 0);
  EXPECT_EQ(Canonical(out), Canonical(tmp + "/whole"));
}

TEST(SpotsimMerge, IntoANestedNewFolderWithOneParsedMeta) {
  const std::string tmp = TempDir("nested");
  const std::string sc = WriteScenario(tmp, "[straight]", 2);
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/p" + std::to_string(i), "--shard",
                              std::to_string(i) + "/2", "--progress", "never"}).exit_code, 0);
  }
  const Result m = RunTool(kFake, {"merge", tmp + "/p0", tmp + "/p1", "--out", tmp + "/a/b/c"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(CountRows(Canonical(tmp + "/a/b/c")), 3 * 2);
  const std::string meta = ReadFile(tmp + "/a/b/c/meta.json");
  EXPECT_NE(meta.find("\"tool\": \"spotsim merge\""), std::string::npos);
  EXPECT_NE(meta.find("\"source_meta\""), std::string::npos);
  // The merged folder is itself a part of the same campaign: it merges again.
  EXPECT_EQ(RunTool(kFake, {"merge", tmp + "/a/b/c", "--out", tmp + "/again"}).exit_code, 0);
}

TEST(SpotsimMerge, PartsOfTwoDifferentCampaignsAreRefused) {
  const std::string tmp = TempDir("twocamps");
  const std::string sc = WriteScenario(tmp, "[straight]", 2);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/p0", "--shard", "0/2", "--progress", "never"}).exit_code, 0);
  ASSERT_EQ(RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/p1", "--shard", "1/2", "--seed", "9", "--progress",
                            "never"}).exit_code, 0);
  const Result m = RunTool(kFake, {"merge", tmp + "/p0", tmp + "/p1", "--out", tmp + "/m"});
  EXPECT_EQ(m.exit_code, 2) << m.err;
  EXPECT_NE(m.err.find("campaign.seed"), std::string::npos) << m.err;
  EXPECT_FALSE(Exists(tmp + "/m"));
}

TEST(SpotsimRun, DefaultOutIsOutScenarioNeverResultsAndVersionNamesTheRevision) {
  const std::string tmp = TempDir("defaultout");
  const std::string sc = WriteScenario(tmp, "[straight]", 1);
  const std::string cmd = "cd '" + tmp + "' && '" + kFake + "' run --scenario '" + sc +
                          "' --obstacles 0 --progress never > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(Exists(tmp + "/out/fakecamp/trials.csv"));
  EXPECT_FALSE(Exists(tmp + "/results"));
  const Result v = RunTool(kSpotsim, {"--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE((v.out + v.err).find("spotsim "), std::string::npos);
  EXPECT_EQ((v.out + v.err).find("unknown"), std::string::npos) << "built outside git? " << v.out;
}

namespace {

// The text between "<!-- BEGIN MARKER -->\n" and "<!-- END MARKER -->" of a file ("" when absent).
std::string Section(const std::string& text, const std::string& marker) {
  const std::string begin = "<!-- BEGIN " + marker + " -->\n", end = "<!-- END " + marker + " -->";
  const std::size_t b = text.find(begin);
  const std::size_t e = text.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "";
  return text.substr(b + begin.size(), e - b - begin.size());
}

// The registry's names, as the binary reports them for an unknown method ("(known: a, b, c)").
std::vector<std::string> RegisteredMethods(const std::string& binary) {
  const Result r = RunTool(binary, {"run", "--scenario", SourceFile("scenarios/smoke.yaml"), "--method",
                                    "zzzz-no-such-method", "--out", ::testing::TempDir() + "/never"});
  const std::size_t k = r.err.find("(known: ");
  std::vector<std::string> names;
  if (k == std::string::npos) return names;
  std::string list = r.err.substr(k + 8, r.err.find(')', k) - k - 8);
  std::stringstream ss(list);
  for (std::string n; std::getline(ss, n, ',');) names.push_back(n.substr(n.find_first_not_of(' ')));
  return names;
}

}  // namespace

TEST(SpotsimDocs, SchemaScenarioSectionIsCurrent) {
  const Result r = RunTool(kSpotsim, {"schema", "--format", "md"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_NE(r.out.find("| `vehicle.physics_hz` |"), std::string::npos) << r.out;
  EXPECT_EQ(Section(ReadFile(SourceFile("results/SCHEMA.md")), "spotsim schema --format md"), r.out)
      << "results/SCHEMA.md \"Scenario files\" is stale: paste `build/bin/spotsim schema --format md` between its markers";
}

TEST(SpotsimDocs, ReadmeMethodsSectionIsCurrent) {
  const Result r = RunTool(kSpotsim, {"methods", "--format", "md"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string want = r.out;  // the README nests the methods one heading level deeper
  for (std::size_t p = want.find("### `"); p != std::string::npos; p = want.find("### `", p + 5)) want.insert(p, "#"), ++p;
  EXPECT_EQ(Section(ReadFile(SourceFile("README.md")), "spotsim methods --format md"), want)
      << "README.md \"Methods\" is stale: paste `build/bin/spotsim methods --format md` (### -> ####) between its markers";
}

TEST(SpotsimMethods, ListsEveryRegisteredMethodWithItsOptions) {
  const std::vector<std::string> names = RegisteredMethods(kSpotsim);
  ASSERT_GE(names.size(), 6u);
  for (const char* n : {"spot", "spot-nobackup", "sogm", "super-1", "super-5", "straight"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  const Result md = RunTool(kSpotsim, {"methods", "--format", "md"});
  const Result text = RunTool(kSpotsim, {"methods"});
  ASSERT_EQ(md.exit_code, 0);
  ASSERT_EQ(text.exit_code, 0);
  for (const std::string& n : names) {
    EXPECT_NE(md.out.find("### `" + n + "`"), std::string::npos) << n << "\n" << md.out;
    EXPECT_NE(("\n" + text.out).find("\n" + n + "  (caps "), std::string::npos) << n << "\n" << text.out;
  }
  // Defaults come from the method's default options: straight flies at 1 m/s, super-5 at 5.
  EXPECT_NE(md.out.find("| `max_speed_mps` | double | 1 | m/s |"), std::string::npos) << md.out;
  const std::size_t super5 = md.out.find("### `super-5`");
  ASSERT_NE(super5, std::string::npos);
  EXPECT_EQ(md.out.find("| `max_speed_mps` | double | 5 | m/s |", super5),
            md.out.find("| `max_speed_mps` |", super5));
  // An option a method accepts is listed: every name the registry rejects as unknown is absent.
  const Result bad = RunTool(kSpotsim, {"methods", "--format", "html"});
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(SpotsimInput, DidYouMeanForCommandsAndMethods) {
  const std::string tmp = TempDir("didyoumean");
  const Result cmd = RunTool(kSpotsim, {"rnu", "--scenario", SourceFile("scenarios/smoke.yaml")});
  EXPECT_EQ(cmd.exit_code, 2);
  EXPECT_NE(cmd.err.find("spotsim: error: unknown command 'rnu'; did you mean 'run'?"), std::string::npos) << cmd.err;
  const Result tbl = RunTool(kSpotsim, {"tabel", tmp});
  EXPECT_NE(tbl.err.find("did you mean 'table'?"), std::string::npos) << tbl.err;
  const Result m = RunTool(kSpotsim, {"run", "--scenario", SourceFile("scenarios/smoke.yaml"), "--method", "supr-5",
                                      "--out", tmp + "/o"});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("spotsim: error: --method: unknown method 'supr-5'; did you mean 'super-5'?"), std::string::npos)
      << m.err;
  EXPECT_FALSE(Exists(tmp + "/o"));
}

TEST(SpotsimInput, TypedValidatorsRejectBadValuesWithExitTwoAndWriteNothing) {
  const std::string tmp = TempDir("validators");
  const std::string smoke = SourceFile("scenarios/smoke.yaml");
  const std::vector<std::vector<std::string>> run_cases = {
      {"--seed", "-1"},          {"--seed", "18446744073709551616"}, {"--obstacles", "5,-1"},
      {"--obstacles", "100001"}, {"--trials", "1000001"},            {"--jobs", "4097"},
      {"--watchdog-s", "-1"},    {"--trace", "some"},                {"--progress", "auto,never"}};
  int i = 0;
  for (const auto& c : run_cases) {
    const std::string out = tmp + "/out" + std::to_string(i++);
    std::vector<std::string> args = {"run", "--scenario", smoke, "--out", out, "--progress", "never"};
    args.insert(args.end(), c.begin(), c.end());
    const Result r = RunTool(kSpotsim, args);
    EXPECT_EQ(r.exit_code, 2) << c[0] << " " << c[1] << "\n" << r.err;
    EXPECT_NE(r.err.find("spotsim: error: " + c[0]), std::string::npos) << c[0] << "\n" << r.err;
    EXPECT_FALSE(Exists(out)) << c[0] << " " << c[1];
  }
  const Result missing = RunTool(kSpotsim, {"run", "--scenario", tmp + "/none.yaml", "--out", tmp + "/m"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--scenario"), std::string::npos) << missing.err;
  EXPECT_FALSE(Exists(tmp + "/m"));
  for (const std::vector<std::string>& c : std::vector<std::vector<std::string>>{
           {"table", tmp, "--format", "html"}, {"table", tmp + "/nothing"}, {"schema", "--format", "json"},
           {"merge", tmp + "/nothing", "--out", tmp + "/merged"}}) {
    const Result r = RunTool(kSpotsim, c);
    EXPECT_EQ(r.exit_code, 2) << c[0] << "\n" << r.err;
    EXPECT_NE(r.err.find("spotsim: error: "), std::string::npos) << r.err;
  }
  EXPECT_FALSE(Exists(tmp + "/merged"));
  // --help shows the types, not TEXT for everything.
  const Result help = RunTool(kSpotsim, {"run", "--help"});
  EXPECT_NE(help.out.find("--trials INT"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--seed UINT64"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--progress auto|always|never"), std::string::npos) << help.out;
}

TEST(SpotsimRun, ProgressAutoIsSilentOffATerminalAndAlwaysIsNot) {
  // stderr is a file here (not a terminal): auto prints no progress line, always does.
  const std::string tmp = TempDir("progress");
  const std::string sc = WriteScenario(tmp, "[straight]", 2);
  const Result a = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/auto"});
  const Result w = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/always", "--progress", "always"});
  const Result n = RunTool(kFake, {"run", "--scenario", sc, "--out", tmp + "/never", "--progress", "never"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(w.exit_code, 0) << w.err;
  ASSERT_EQ(n.exit_code, 0) << n.err;
  EXPECT_EQ(a.err.find("/6 trials (+0 resumed)"), std::string::npos) << a.err;
  EXPECT_NE(w.err.find("6/6 trials (+0 resumed)"), std::string::npos) << w.err;
  EXPECT_NE(a.err.find("6 trials run"), std::string::npos) << a.err;  // the closing summary
  EXPECT_EQ(n.err, "");
}

// ---- Variants and --set-option (issue 20) through the real binary ----
namespace {

// smoke.yaml's world with the given methods list (YAML text) and one trial at 5 obstacles.
std::string VariantScenario(const std::string& dir, const std::string& methods) {
  const std::string path = dir + "/v.yaml";
  std::ofstream(path) << "name: smoke\n"
                         "arena: {lo: [0, -8, 0], hi: [16, 8, 6]}\n"
                         "start: [0, 0, 1.5]\n"
                         "goal: [16, 0, 1.5]\n"
                         "time_limit_s: 25\n"
                         "obstacles: {counts: [5], diameter_m: [0.4, 1.0], speed_mps: [0.0, 0.5]}\n"
                         "sensor: {kind: lidar, rate_hz: 5, lidar_horizontal_rays: 90, lidar_vertical_rays: 8}\n"
                         "campaign:\n"
                         "  methods: " + methods + "\n"
                         "  trials: 1\n"
                         "  seed: 7\n";
  return path;
}

// The canonical rows of DIR with the method column renamed from `from` to `to`.
std::string Renamed(const std::string& dir, const std::string& from, const std::string& to) {
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  EXPECT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e)) << e;
  for (auto& r : rows)
    if (r.method == from) r.method = to;
  spot::campaign::SortCanonical(&rows);
  std::string s;
  for (const auto& r : rows) s += spot::campaign::DeterministicRow(r);
  return s;
}

}  // namespace

TEST(SpotsimVariants, SpotAndAVariantInOneCampaignEqualTwoSeparateRuns) {
  const std::string tmp = TempDir("variants");
  const std::string both = VariantScenario(
      tmp, "[spot, {name: spot-300, base: spot, label: \"SPOT (300 samples)\", options: {initial_samples: 300}}]");
  const Result a = RunTool(kSpotsim, {"run", "--scenario", both, "--out", tmp + "/both", "--progress", "never"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const std::string one = VariantScenario(tmp + "", "[spot]");
  const Result b = RunTool(kSpotsim, {"run", "--scenario", one, "--out", tmp + "/spot", "--progress", "never"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const Result c = RunTool(kSpotsim, {"run", "--scenario", one, "--set-option", "spot.initial_samples=300", "--out",
                                      tmp + "/spot300", "--progress", "never"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  // The variant's rows are those of its base run with the same option, under its own name.
  EXPECT_EQ(Renamed(tmp + "/both", "", ""), Renamed(tmp + "/spot", "", "") + Renamed(tmp + "/spot300", "spot", "spot-300"));
  const std::string meta = ReadFile(tmp + "/both/meta.json");
  EXPECT_NE(meta.find("\"base\": \"spot\""), std::string::npos) << meta;
  EXPECT_NE(meta.find("\"initial_samples\": \"300\""), std::string::npos) << meta;
  EXPECT_NE(meta.find("\"refine_samples\": \"150\""), std::string::npos) << meta;  // every resolved option
  // Merge: parts whose variants agree are accepted; a part whose variant differs is refused with
  // the differing key.
  const std::string other = tmp + "/o";
  ::mkdir(other.c_str(), 0755);
  const std::string differ = VariantScenario(other, "[{name: spot-300, base: spot, options: {initial_samples: 400}}]");
  const Result d = RunTool(kSpotsim, {"run", "--scenario", differ, "--obstacles", "6", "--out", tmp + "/differ", "--progress", "never"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const Result refused = RunTool(kSpotsim, {"merge", tmp + "/both", tmp + "/differ", "--out", tmp + "/m1"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("campaign.methods.spot-300.options.initial_samples (300 vs 400)"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(Exists(tmp + "/m1/trials.csv"));
  const Result agree = RunTool(kSpotsim, {"run", "--scenario", both, "--obstacles", "6", "--out", tmp + "/agree", "--progress", "never"});
  ASSERT_EQ(agree.exit_code, 0) << agree.err;
  const Result merged = RunTool(kSpotsim, {"merge", tmp + "/both", tmp + "/agree", "--out", tmp + "/m2"});
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
}

TEST(SpotsimVariants, BadVariantsAndSetOptionsExitTwoAtTheirPlace) {
  const std::string tmp = TempDir("badvariants");
  struct Case {
    std::string methods, at, want;  // the error is at the last occurrence of `at`
  };
  const std::vector<Case> cases = {
      {"[spot, {name: spot-x, base: spto}]", "spto", "unknown base method 'spto'; did you mean 'spot'?"},
      {"[{name: spot-x, base: spot, options: {initial_sample: 5}}]", "5", "unknown option 'initial_sample'"},
      {"[{name: sogm, base: spot}]", "sogm", "campaign.methods[0]: variant name 'sogm' is a registered method"},
      {"[{name: spot-x, base: spot, options: {commit_fraction: 2}}]", "2", "option 'commit_fraction' of method 'spot-x' value 2 is outside [0, 1]"},
      {"[{name: super-x, base: super-5, options: {replan_period_s: 0.1}}]", "0.1", "it was renamed 'period_s'"},
      {"[spot, spot]", "spot", "listed twice"},
      // A method name is a bare trials.csv field and names trace files.
      {"[{name: \"spot,x\", base: spot}]", "\"spot,x\"", "use letters, digits, '-', '_' and '.' only"},
      {"[{name: a/b, command: [python3], caps: {speed_mps: 1, accel_mps2: 2}}]", "a/b", "use letters, digits"},
  };
  for (const Case& c : cases) {
    const std::string f = VariantScenario(tmp, c.methods);
    const Result r = RunTool(kSpotsim, {"run", "--scenario", f, "--out", tmp + "/out", "--progress", "never"});
    EXPECT_EQ(r.exit_code, 2) << c.methods;
    // Line 9 is `  methods: [...]`: the list starts at column 12.
    const std::string where = f + ":9:" + std::to_string(12 + c.methods.rfind(c.at)) + ": error: ";
    EXPECT_NE(r.err.find(where), std::string::npos) << where << "\n" << r.err;
    EXPECT_NE(r.err.find(c.want), std::string::npos) << c.methods << "\n" << r.err;
    EXPECT_FALSE(Exists(tmp + "/out")) << c.methods;
  }
  const std::string f = VariantScenario(tmp, "[spot]");
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--set-option", "spot.initial_samples=2.5"}, {"--set-option", "spot.initial_samples"},
        {"--set-option", "sogm.period_s=1"}, {"--set-option", "spot.nope=1"}, {"--set-option", "spot.period_s=fast"}}) {
    std::vector<std::string> args = {"run", "--scenario", f, "--out", tmp + "/out", "--progress", "never"};
    args.insert(args.end(), flags.begin(), flags.end());
    const Result r = RunTool(kSpotsim, args);
    EXPECT_EQ(r.exit_code, 2) << flags[1] << "\n" << r.err;
    EXPECT_NE(r.err.find("error:"), std::string::npos) << flags[1] << "\n" << r.err;
    EXPECT_FALSE(Exists(tmp + "/out")) << flags[1];
  }
  // --method accepts a variant name.
  const std::string v = VariantScenario(tmp, "[spot, {name: spot-x, base: spot, options: {initial_samples: 5}}]");
  const Result ok = RunTool(kSpotsim, {"validate", v});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const Result only = RunTool(kSpotsim, {"run", "--scenario", v, "--method", "spot-x", "--out", tmp + "/only",
                                         "--obstacles", "0", "--progress", "never"});
  EXPECT_EQ(only.exit_code, 0) << only.err;
  EXPECT_NE(ReadFile(tmp + "/only/trials.csv").find("smoke,spot-x,0,0,"), std::string::npos);
}
