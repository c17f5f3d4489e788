// Hostile input and faults against the real binary (issue 25): no fault loses, duplicates or
// mixes a row. One group per class of fault: keyed rows, one writer per folder, configuration
// bound to the rows, atomic folders, bounded parsing, resource limits, exit codes and messages,
// and a property test of random kill / resume / merge / report interleavings.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>

#include <chrono>
#include <map>
#include <set>

#include "cli_harness.hpp"
#include "spot/campaign/output_lock.hpp"
#include "spot/campaign/runner.hpp"
#include "spot/core/rng.hpp"
#include "spot/scenario/scenario_io.hpp"

namespace {

// smoke.yaml's world with `counts` and `trials` (a few 0.1 s trials of `straight`).
std::string TinyScenario(const std::string& dir, const std::string& counts, int trials, const std::string& extra = "") {
  const std::string path = dir + "/tiny.yaml";
  std::ofstream f(path);
  f << "name: tiny\narena: {lo: [0, -8, 0], hi: [16, 8, 6]}\nstart: [0, 0, 1.5]\ngoal: [16, 0, 1.5]\n"
       "time_limit_s: 25\nobstacles:\n  counts: " << counts << "\n  diameter_m: [0.4, 1.0]\n  speed_mps: [0.0, 0.5]\n"
       "sensor: {kind: lidar, rate_hz: 5, lidar_horizontal_rays: 90, lidar_vertical_rays: 8}\n"
       "campaign:\n  methods: [straight]\n  trials: " << trials << "\n  seed: 7\n" << extra;
  return path;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Every entry of a folder (recursively), as relative paths.
void ListTree(const std::string& dir, const std::string& rel, std::set<std::string>* out) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    out->insert(rel + n);
    struct stat st;
    if (::stat((dir + "/" + n).c_str(), &st) == 0 && S_ISDIR(st.st_mode)) ListTree(dir + "/" + n, rel + n + "/", out);
  }
  ::closedir(d);
}

// Names left by an interrupted writer: temporaries and lock files.
std::vector<std::string> Leftovers(const std::string& dir) {
  std::set<std::string> all;
  ListTree(dir, "", &all);
  std::vector<std::string> bad;
  for (const std::string& n : all)
    if (n.find(".tmp") != std::string::npos || n.find(spot::campaign::kOutputLockName) != std::string::npos)
      bad.push_back(n);
  return bad;
}

std::vector<std::string> RunArgs(const std::string& sc, const std::string& out, std::vector<std::string> more = {}) {
  std::vector<std::string> a = {"run", "--scenario", sc, "--out", out, "--progress", "never"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// spotsim has a working `report` only when built with the renderer (its `report --help` answers
// either way, so the build says).
#ifdef SPOT_HAVE_REPORT
bool HasReport() { return true; }
#else
bool HasReport() { return false; }
#endif

// ---- Keyed rows --------------------------------------------------------------------------

TEST(RobustKeys, DuplicateSweepValuesAndDuplicateMethodsAreRefusedAtValidation) {
  const std::string tmp = TempDir("rk_dup");
  const std::string sc = TinyScenario(tmp, "[0]", 1, "  sweep: {planning.latency_s: [0.05, 0.05]}\n");
  const Result v = RunTool(kSpotsim, {"validate", sc});
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("tiny.yaml:15:38:"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("listed twice"), std::string::npos) << v.err;
  const std::string plain = TinyScenario(tmp, "[0]", 1);
  const Result m = RunTool(kSpotsim, RunArgs(plain, tmp + "/out", {"--method", "straight,straight"}));
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("--method: method 'straight' is listed twice"), std::string::npos) << m.err;
  EXPECT_FALSE(Exists(tmp + "/out"));
}

TEST(RobustKeys, ARowAppendedTwiceIsRefusedByEveryReaderNamingBothLines) {
  const std::string tmp = TempDir("rk_twice");
  const std::string sc = TinyScenario(tmp, "[0, 5]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out")).exit_code, 0);
  const std::string csv = tmp + "/out/trials.csv";
  const std::vector<std::string> lines = Lines(ReadFile(csv));
  ASSERT_EQ(lines.size(), 5u);
  WriteText(csv, ReadFile(csv) + lines[2] + "\n");  // line 3 again, as line 6
  const std::string before = ReadFile(csv);
  std::vector<std::vector<std::string>> readers = {{"table", tmp + "/out"},
                                                   {"merge", tmp + "/out", "--out", tmp + "/merged"},
                                                   RunArgs(sc, tmp + "/out", {"--resume"})};
  if (HasReport()) readers.push_back({"report", tmp + "/out", "--max-clips", "0"});
  for (const std::vector<std::string>& args : readers) {
    const Result r = RunTool(kSpotsim, args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("trials.csv:6:1:"), std::string::npos) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("also at line 3"), std::string::npos) << args[0] << ": " << r.err;
  }
  EXPECT_EQ(ReadFile(csv), before);
  EXPECT_FALSE(Exists(tmp + "/merged"));
}

TEST(RobustKeys, ASweepTruncatedToItsFirstRowResumesEveryOtherCell) {
  const std::string tmp = TempDir("rk_sweep");
  const std::string sc = TinyScenario(tmp, "[0]", 1, "  sweep: {planning.latency_s: [0.05, 0.1]}\n");
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/ref")).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out")).exit_code, 0);
  const std::vector<std::string> lines = Lines(ReadFile(tmp + "/out/trials.csv"));
  ASSERT_EQ(lines.size(), 3u);
  WriteText(tmp + "/out/trials.csv", lines[0] + "\n" + lines[1] + "\n");
  const Result r = RunTool(kSpotsim, RunArgs(sc, tmp + "/out", {"--resume"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Canonical(tmp + "/out"), Canonical(tmp + "/ref"));
}

// ---- One writer per folder ----------------------------------------------------------------

TEST(RobustLock, OfTwoRunsStartedAtOnceOneWritesAndTheOtherExitsTwoNamingItsPid) {
  const std::string tmp = TempDir("rl_two");
  const std::string sc = TinyScenario(tmp, "[0, 5]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/ref")).exit_code, 0);
  for (int round = 0; round < 3; ++round) {
    const std::string out = tmp + "/out" + std::to_string(round);
    const pid_t a = Spawn(kSpotsim, RunArgs(sc, out), tmp + "/a");
    const pid_t b = Spawn(kSpotsim, RunArgs(sc, out), tmp + "/b");
    const Result ra = Wait(a, tmp + "/a"), rb = Wait(b, tmp + "/b");
    const Result& loser = ra.exit_code == 0 ? rb : ra;
    EXPECT_TRUE(ra.exit_code == 0 || rb.exit_code == 0) << ra.err << rb.err;
    EXPECT_EQ(loser.exit_code, 2) << loser.err;  // busy, or (if it came second) "trials.csv exists"
    EXPECT_EQ(loser.err.find("internal error"), std::string::npos) << loser.err;
    EXPECT_EQ(Canonical(out), Canonical(tmp + "/ref"));
    EXPECT_TRUE(Leftovers(out).empty()) << Leftovers(out).front();
  }
  // While a writer holds the folder, a second one is refused with the holder's pid.
  const std::string slow = TempDir("rl_slow");
  const std::string fsc = slow + "/f.yaml";
  WriteText(fsc, "name: f\nobstacles: {counts: [0]}\ncampaign: {methods: [fake], trials: 40, seed: 1}\n");
  const pid_t holder = Spawn(kFake, RunArgs(fsc, slow + "/out"), slow + "/h", "FAKE_SLEEP_MS=50");
  for (int i = 0; i < 200 && !Exists(slow + "/out/" + spot::campaign::kOutputLockName); ++i) ::usleep(10000);
  const Result second = RunTool(kFake, RunArgs(fsc, slow + "/out", {"--resume"}));
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_NE(second.err.find("(pid " + std::to_string(holder) + ")"), std::string::npos) << second.err;
  const Result merge = RunTool(kFake, {"merge", slow + "/out", "--out", slow + "/out"});
  EXPECT_EQ(merge.exit_code, 2) << merge.err;
  EXPECT_EQ(Wait(holder, slow + "/h").exit_code, 0);
  EXPECT_EQ(CountRows(Canonical(slow + "/out")), 40);
}

TEST(RobustLock, TwoResumesAtOnceBothKilledThenOneResumeHasEveryTrialOnce) {
  const std::string tmp = TempDir("rl_resume");
  const std::string fsc = tmp + "/f.yaml";
  WriteText(fsc, "name: f\nobstacles: {counts: [0, 5]}\ncampaign: {methods: [fake, straight], trials: 15, seed: 2}\n");
  ASSERT_EQ(RunTool(kFake, RunArgs(fsc, tmp + "/ref", {"--jobs", "2"})).exit_code, 0);
  const std::string out = tmp + "/out";
  spot::Rng rng(25);
  for (int round = 0; round < 3; ++round) {
    std::vector<std::string> args = RunArgs(fsc, out, {"--jobs", "2"});
    if (round > 0) args.push_back("--resume");
    const pid_t a = Spawn(kFake, args, tmp + "/a", "FAKE_SLEEP_MS=8");
    if (round == 0) ::usleep(20000), args.push_back("--resume");
    const pid_t b = Spawn(kFake, args, tmp + "/b", "FAKE_SLEEP_MS=8");
    ::usleep(static_cast<useconds_t>(rng.uniform(30e3, 150e3)));
    ::kill(a, SIGKILL);
    ::kill(b, SIGKILL);
    Wait(a, tmp + "/a");
    Wait(b, tmp + "/b");
  }
  const Result fin = RunTool(kFake, RunArgs(fsc, out, {"--resume", "--jobs", "2"}));
  ASSERT_EQ(fin.exit_code, 0) << fin.err;
  EXPECT_EQ(Canonical(out), Canonical(tmp + "/ref"));
  EXPECT_TRUE(Leftovers(out).empty());
}

// ---- Configuration bound to the rows --------------------------------------------------------

TEST(RobustConfig, ResumeWithoutMetaIsRefusedUnlessForcedAndForeignSeedsAreRefused) {
  const std::string tmp = TempDir("rc_meta");
  const std::string sc = TinyScenario(tmp, "[0]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out")).exit_code, 0);
  ::unlink((tmp + "/out/meta.json").c_str());
  const std::string rows = ReadFile(tmp + "/out/trials.csv");
  // Another time limit: without meta.json nothing would tell.
  const std::string other = tmp + "/other.yaml";
  WriteText(other, ReadFile(sc).replace(ReadFile(sc).find("time_limit_s: 25"), 16, "time_limit_s: 30"));
  const Result r = RunTool(kSpotsim, RunArgs(other, tmp + "/out", {"--resume", "--trials", "3"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("meta.json is missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force-config"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(tmp + "/out/trials.csv"), rows);
  EXPECT_FALSE(Exists(tmp + "/out/meta.json"));
  EXPECT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out", {"--resume", "--force-config"})).exit_code, 0);
  // A row whose seed this campaign does not give (another campaign's row) is refused.
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/s1")).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/s2", {"--seed", "8", "--obstacles", "5"})).exit_code, 0);
  std::vector<std::string> foreign = Lines(ReadFile(tmp + "/s2/trials.csv"));
  WriteText(tmp + "/s1/trials.csv", ReadFile(tmp + "/s1/trials.csv") + foreign[1] + "\n");
  const Result f = RunTool(kSpotsim, RunArgs(sc, tmp + "/s1", {"--resume", "--obstacles", "0,5"}));
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_NE(f.err.find("trial straight/5/0 has seed"), std::string::npos) << f.err;
}

TEST(RobustConfig, MergeOfCampaignsDifferingInMethodOptionsNamesTheKeyAndNoEqualHashes) {
  const std::string tmp = TempDir("rc_hash");
  const std::string a = TinyScenario(tmp, "[0]", 1);
  std::string text = ReadFile(a);
  text.replace(text.find("methods: [straight]"), 19, "methods: [{name: straight, options: {max_speed_mps: 0.8}}]");
  WriteText(tmp + "/b.yaml", text);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(a, tmp + "/a")).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(tmp + "/b.yaml", tmp + "/b", {"--trials", "2"})).exit_code, 0);
  const Result r = RunTool(kSpotsim, {"merge", tmp + "/a", tmp + "/b", "--out", tmp + "/m"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("straight"), std::string::npos) << r.err;
  // The hash covers the world only: printed twice it would read "the same configuration".
  const std::size_t at = r.err.find("config_hash ");
  if (at != std::string::npos) {
    EXPECT_NE(r.err.substr(at + 12, 16), r.err.substr(at + 12 + 16 + 4, 16)) << r.err;
  }
  // Another time limit: both hashes, distinct, and the key.
  std::string c = ReadFile(a);
  c.replace(c.find("time_limit_s: 25"), 16, "time_limit_s: 31");
  WriteText(tmp + "/c.yaml", c);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(tmp + "/c.yaml", tmp + "/c", {"--trials", "2"})).exit_code, 0);
  const Result rc = RunTool(kSpotsim, {"merge", tmp + "/a", tmp + "/c", "--out", tmp + "/m"});
  EXPECT_EQ(rc.exit_code, 2);
  EXPECT_NE(rc.err.find("time_limit_s"), std::string::npos) << rc.err;
  const std::size_t h = rc.err.find("config_hash ");
  ASSERT_NE(h, std::string::npos) << rc.err;
  EXPECT_NE(rc.err.substr(h + 12, 16), rc.err.substr(h + 12 + 16 + 4, 16)) << rc.err;
  EXPECT_FALSE(Exists(tmp + "/m"));
}

// ---- Atomic folders -----------------------------------------------------------------------

TEST(RobustAtomic, AMergeKilledBeforeItsTrialsCsvIsRunAgainAndStaleTemporariesGo) {
  const std::string tmp = TempDir("ra_merge");
  const std::string sc = TinyScenario(tmp, "[0]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/p0", {"--shard", "0/2"})).exit_code, 0);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/p1", {"--shard", "1/2"})).exit_code, 0);
  // What a kill at any moment before the commit point leaves: meta.json, temporaries, a lock file.
  ::mkdir((tmp + "/m").c_str(), 0755);
  WriteText(tmp + "/m/meta.json", "{}");
  WriteText(tmp + "/m/trials.csv.tmp.12345.0", "scenario,method\ntorn");
  WriteText(tmp + "/m/meta.json.tmp", "{");
  WriteText(tmp + "/m/.spotsim.lock", "12345\n");
  const Result r = RunTool(kSpotsim, {"merge", tmp + "/p0", tmp + "/p1", "--out", tmp + "/m"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CountRows(Canonical(tmp + "/m")), 2);
  EXPECT_TRUE(Leftovers(tmp + "/m").empty()) << Leftovers(tmp + "/m").front();
  // The merged folder merges and resumes again.
  EXPECT_EQ(RunTool(kSpotsim, {"merge", tmp + "/m", "--out", tmp + "/m2"}).exit_code, 0);
  EXPECT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/m", {"--resume"})).exit_code, 0);
}

// ---- Bounded parsing ------------------------------------------------------------------------

// CPU seconds of the children that ended since the last call (robust to a loaded machine).
double ChildCpuSeconds() {
  static double last = 0;
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  const double now = u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  const double d = now - last;
  last = now;
  return d;
}

std::string ValueList(int n, double base, double step) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::to_string(base + step * i);
  return "[" + s + "]";
}

TEST(RobustParsing, NestedAliasesAreRefusedAtTheirLineAndColumnFast) {
  const std::string tmp = TempDir("rp_laughs");
  std::string doc = "name: laughs\nobstacles: {counts: [0]}\nx:\n  - &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
  for (char c = 'b'; c <= 'i'; ++c) {
    const char p = static_cast<char>(c - 1);
    doc += std::string("  - &") + c + " [*" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p + ", *" + p +
           ", *" + p + ", *" + p + ", *" + p + "]\n";
  }
  doc += "campaign: {methods: [straight], sweep: {planning.latency_s: *i}}\n";
  WriteText(tmp + "/l.yaml", doc);
  ChildCpuSeconds();
  const Result r = RunTool(kSpotsim, {"validate", tmp + "/l.yaml"});
  EXPECT_LT(ChildCpuSeconds(), 1.0);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("l.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expands (through aliases)"), std::string::npos) << r.err;
  // Nesting without aliases: refused by depth.
  WriteText(tmp + "/d.yaml", "name: deep\nx: " + std::string(200, '[') + std::string(200, ']') + "\n");
  const Result d = RunTool(kSpotsim, {"validate", tmp + "/d.yaml"});
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("d.yaml:2:"), std::string::npos) << d.err;
}

TEST(RobustParsing, SweepValidationIsLinearInTheCellsAndTheProductIsCappedBeforeExpansion) {
  const std::string tmp = TempDir("rp_sweep");
  // 25 x 100 and 100 x 100 cells: the CPU time per cell must not grow (it did, quadratically).
  double per_cell[2];
  const int firsts[2] = {25, 100};
  for (int i = 0; i < 2; ++i) {
    const std::string sc = TinyScenario(tmp, "[0]", 1, "  sweep:\n    planning.latency_s: " + ValueList(firsts[i], 0.001, 0.001) +
                                                           "\n    time_limit_s: " + ValueList(100, 10, 1) + "\n");
    ChildCpuSeconds();
    const Result r = RunTool(kSpotsim, {"validate", sc});
    const double cpu = ChildCpuSeconds();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("(scenario 'tiny', " + std::to_string(firsts[i] * 100) + " trials)"), std::string::npos) << r.out;
    per_cell[i] = cpu / (firsts[i] * 100);
    // No absolute time bound: a test asserts the property (linear in the cells), a benchmark
    // measures the speed (0.53 s CPU for the 100 x 100 sweep, Release; several times that under
    // the sanitizers).
  }
  EXPECT_LT(per_cell[1], 2.0 * per_cell[0] + 2e-5) << per_cell[0] << " vs " << per_cell[1] << " s per cell";
  // 100 x 100 x 100: refused before expansion, at the sweep's mark.
  const std::string cube = TinyScenario(tmp, "[0]", 1, "  sweep:\n    planning.latency_s: " + ValueList(100, 0.001, 0.001) +
                                                           "\n    time_limit_s: " + ValueList(100, 10, 1) +
                                                           "\n    sensor.lidar_horizontal_rays: " + ValueList(100, 10, 1) + "\n");
  ChildCpuSeconds();
  const Result c = RunTool(kSpotsim, {"validate", cube});
  EXPECT_LT(ChildCpuSeconds(), 1.0);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("tiny.yaml:16:5:"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("1000000 cells"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("at most " + std::to_string(spot::scenario::kMaxSweepCells)), std::string::npos) << c.err;
}

// ---- Resource limits --------------------------------------------------------------------------

// spotsim under `ulimit -f BLOCKS` (1 KiB blocks).
Result RunLimited(int blocks, const std::vector<std::string>& args) {
  std::string cmd = "ulimit -f " + std::to_string(blocks) + "; exec '" + std::string(kSpotsim) + "'";
  for (const std::string& a : args) cmd += " '" + a + "'";
  return RunTool("/bin/sh", {"-c", cmd});
}

TEST(RobustLimits, AFileSizeLimitIsAMessageAndExitOneWithNothingTorn) {
  const std::string tmp = TempDir("rx_fsize");
  const std::string sc = TinyScenario(tmp, "[0, 5]", 2);
  const Result r = RunLimited(2, RunArgs(sc, tmp + "/out"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_TRUE(Leftovers(tmp + "/out").empty()) << Leftovers(tmp + "/out").front();
  EXPECT_FALSE(Exists(tmp + "/out/trials.csv"));
}

TEST(RobustLimits, ATraceCutByTheLimitIsAnErrorRowThatResumeRunsAgain) {
  const std::string tmp = TempDir("rx_trace");
  const std::string sc = TinyScenario(tmp, "[5]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/ref")).exit_code, 0);
  const Result r = RunLimited(40, RunArgs(sc, tmp + "/out", {"--trace"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(spot::campaign::ReadTrialsCsv(tmp + "/out/trials.csv", &rows, &e)) << e;
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.outcome, spot::bench::Outcome::kError);
    EXPECT_EQ(row.message.rfind(spot::campaign::kTraceIncompleteMessage, 0), 0u) << row.message;
    EXPECT_FALSE(Exists(spot::campaign::TracePath(tmp + "/out", row.method, row.obstacles, row.trial)));
  }
  const Result again = RunTool(kSpotsim, RunArgs(sc, tmp + "/out", {"--trace", "--resume"}));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(Canonical(tmp + "/out"), Canonical(tmp + "/ref"));
  for (int t = 0; t < 2; ++t) EXPECT_TRUE(Exists(spot::campaign::TracePath(tmp + "/out", "straight", 5, t)));
}

// ---- Exit codes and messages --------------------------------------------------------------------

TEST(RobustExit, BadOutputPathsAreExitTwoAndTouchNothing) {
  const std::string tmp = TempDir("re_out");
  const std::string sc = TinyScenario(tmp, "[0]", 1);
  WriteText(tmp + "/file", "keep");
  std::vector<std::string> outs = {tmp + "/file", tmp + "/file/below", "/dev/null"};
  if (::geteuid() != 0) {  // root writes anywhere
    ::mkdir((tmp + "/ro").c_str(), 0555);
    outs.push_back(tmp + "/ro/x");
  }
  for (const std::string& o : outs) {
    const Result r = RunTool(kSpotsim, RunArgs(sc, o));
    EXPECT_EQ(r.exit_code, 2) << o << ": " << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    const Result m = RunTool(kSpotsim, {"merge", tmp, "--out", o});
    EXPECT_EQ(m.exit_code, 2) << o << ": " << m.err;
  }
  EXPECT_EQ(ReadFile(tmp + "/file"), "keep");
}

TEST(RobustExit, TrialsCsvAsAFolderIsExitTwoInEveryReaderBeforeAnythingIsRewritten) {
  const std::string tmp = TempDir("re_dir");
  const std::string sc = TinyScenario(tmp, "[0]", 1);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out")).exit_code, 0);
  ::rename((tmp + "/out/trials.csv").c_str(), (tmp + "/rows").c_str());
  ::mkdir((tmp + "/out/trials.csv").c_str(), 0755);
  const std::string meta = ReadFile(tmp + "/out/meta.json");
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           RunArgs(sc, tmp + "/out", {"--resume"}), {"table", tmp + "/out"}, {"merge", tmp + "/out", "--out", tmp + "/m"}}) {
    const Result r = RunTool(kSpotsim, args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("is a folder"), std::string::npos) << r.err;
  }
  EXPECT_EQ(ReadFile(tmp + "/out/meta.json"), meta);
}

TEST(RobustExit, NonFiniteWrongTypeAndCrLfCellsAreRefusedNamingTheColumnOrTheLineEnd) {
  const std::string tmp = TempDir("re_cells");
  const std::string sc = TinyScenario(tmp, "[0]", 2);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/out")).exit_code, 0);
  const std::string good = ReadFile(tmp + "/out/trials.csv");
  const std::vector<std::string> lines = Lines(good);
  // Column 8 is path_length_m, 10 replans, 12 min_clearance_m (inf is its honest value).
  auto with_field = [&](int column, const std::string& value) {
    std::vector<std::string> f;
    std::stringstream ss(lines[1]);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    f[static_cast<std::size_t>(column - 1)] = value;
    std::string row;
    for (const std::string& x : f) row += (row.empty() ? "" : ",") + x;
    return lines[0] + "\n" + row + "\n" + lines[2] + "\n";
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with_field(8, "nan"), "column path_length_m: 'nan' is not a finite number"},
      {with_field(8, "-inf"), "column path_length_m: '-inf' is not a finite number"},
      {with_field(12, "nan"), "column min_clearance_m: 'nan' is not a finite number or inf"},
      {with_field(10, "x"), "column replans: 'x' is not an integer"},
      {lines[0] + "\r\n" + lines[1] + "\r\n", "CR LF"}};
  for (const auto& [text, want] : cases) {
    WriteText(tmp + "/out/trials.csv", text);
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"table", tmp + "/out"}, {"merge", tmp + "/out", "--out", tmp + "/m"}, RunArgs(sc, tmp + "/out", {"--resume"})}) {
      const Result r = RunTool(kSpotsim, args);
      EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
      EXPECT_NE(r.err.find(want), std::string::npos) << args[0] << ": " << r.err;
    }
    EXPECT_EQ(ReadFile(tmp + "/out/trials.csv"), text);
  }
  WriteText(tmp + "/out/trials.csv", with_field(12, "inf"));
  EXPECT_EQ(RunTool(kSpotsim, {"table", tmp + "/out"}).exit_code, 0);
}

TEST(RobustExit, MessagesPrintOpenBoundsAndTheRealWatchdogValue) {
  const std::string tmp = TempDir("re_msg");
  std::string sc = TinyScenario(tmp, "[0]", 1);
  WriteText(sc, ReadFile(sc).replace(ReadFile(sc).find("time_limit_s: 25"), 16, "time_limit_s: 0"));
  const Result r = RunTool(kSpotsim, {"validate", sc});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("time_limit_s: value 0 out of range: must be in (0, "), std::string::npos) << r.err;
  const std::string fsc = tmp + "/f.yaml";
  WriteText(fsc, "name: f\nobstacles: {counts: [0]}\ncampaign: {methods: [hang], trials: 1, seed: 1}\n");
  ASSERT_EQ(RunTool(kFake, RunArgs(fsc, tmp + "/w", {"--watchdog-s", "0.05"})).exit_code, 0);
  EXPECT_NE(ReadFile(tmp + "/w/trials.csv").find("no result after 0.05 s"), std::string::npos)
      << ReadFile(tmp + "/w/trials.csv");
}

// ---- Property: random interleavings never lose or duplicate a row ------------------------------

TEST(RobustProperty, RandomKillsOfRunResumeMergeAndReportNeverLoseOrDuplicateARow) {
  const std::string tmp = TempDir("rprop");
  const std::string sc = TinyScenario(tmp, "[0, 5]", 3);
  ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, tmp + "/ref", {"--jobs", "2"})).exit_code, 0);
  const std::string reference = Canonical(tmp + "/ref");
  ASSERT_EQ(CountRows(reference), 6);
  const bool report = HasReport();
  spot::Rng rng(2512);
  for (int round = 0; round < 2; ++round) {  // two seeded interleavings of 5 steps
    const std::string out = tmp + "/o" + std::to_string(round), merged = tmp + "/m" + std::to_string(round);
    bool started = false;
    for (int step = 0; step < 5; ++step) {
      const int op = static_cast<int>(rng.uniform(0.0, report ? 3.0 : 2.0));
      std::vector<std::string> args;
      if (op == 0 || !started) {
        args = RunArgs(sc, out, {"--jobs", "2"});
        if (started) args.push_back("--resume");
        started = true;
      } else if (op == 1) {
        args = {"merge", out, "--out", merged};
      } else {
        args = {"report", merged, "--max-clips", "0"};
      }
      const std::string log = tmp + "/log" + std::to_string(round) + "_" + std::to_string(step);
      const pid_t pid = Spawn(kSpotsim, args, log);
      ::usleep(static_cast<useconds_t>(rng.uniform(1e3, 250e3)));
      ::kill(pid, SIGKILL);
      const Result r = Wait(pid, log);
      EXPECT_NE(r.exit_code, 1) << args[0] << ": " << r.err;  // refused (2) or killed, never internal
      // Whatever was killed, a folder that has a trials.csv reads: no torn meta, no duplicate.
      for (const std::string& dir : {out, merged}) {
        if (!Exists(dir + "/trials.csv")) continue;
        std::vector<spot::bench::TrialRecord> rows;
        std::string e;
        EXPECT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e)) << e;
        if (dir == merged) {
          EXPECT_TRUE(Exists(dir + "/meta.json"));
        }
      }
    }
    ASSERT_EQ(RunTool(kSpotsim, RunArgs(sc, out, {"--resume", "--jobs", "2"})).exit_code, 0);
    EXPECT_EQ(Canonical(out), reference);
    EXPECT_TRUE(Leftovers(out).empty()) << Leftovers(out).front();
    if (Exists(merged + "/trials.csv")) {
      // A merge that completed holds a subset of the rows, each as in the reference.
      const std::vector<std::string> ref_lines = Lines(reference);
      for (const std::string& l : Lines(Canonical(merged)))
        EXPECT_NE(std::find(ref_lines.begin(), ref_lines.end(), l), ref_lines.end()) << l;
    } else {
      ASSERT_EQ(RunTool(kSpotsim, {"merge", out, "--out", merged}).exit_code, 0);
      EXPECT_EQ(Canonical(merged), reference);
    }
    if (report && CountRows(Canonical(merged)) == 0) {
      // A merge killed early may have completed with no rows: report refuses an empty campaign.
      EXPECT_EQ(RunTool(kSpotsim, {"report", merged, "--max-clips", "0"}).exit_code, 2);
    } else if (report) {
      const Result rep = RunTool(kSpotsim, {"report", merged, "--max-clips", "0"});
      EXPECT_EQ(rep.exit_code, 0) << rep.err;
      EXPECT_TRUE(Exists(merged + "/report/index.html"));
      std::set<std::string> all;
      ListTree(merged, "", &all);
      for (const std::string& n : all) EXPECT_EQ(n.find(".tmp"), std::string::npos) << n;
    }
  }
}

}  // namespace
