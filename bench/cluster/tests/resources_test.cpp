// The resource parsers against hand-computed values, and their refusals.
#include "spot/cluster/resources.hpp"

#include <gtest/gtest.h>

#include "spot/cluster/job_scripts.hpp"
#include "spot/cluster/process.hpp"

namespace spot::cluster {
namespace {

TEST(Resources, WallTimeInSecondsMatchesHandComputedValues) {
  long long s = 0;
  EXPECT_EQ(ParseWallTime("02:00:00", &s), "");
  EXPECT_EQ(s, 7200);
  EXPECT_EQ(ParseWallTime("1-12:30:05", &s), "");
  EXPECT_EQ(s, 36 * 3600 + 30 * 60 + 5);
  EXPECT_EQ(ParseWallTime("0:0:1", &s), "");
  EXPECT_EQ(s, 1);
  EXPECT_EQ(ParseWallTime("100:00:00", &s), "");
  EXPECT_EQ(s, 360000);
}

TEST(Resources, MalformedWallTimeIsRefusedNamingTheFlag) {
  long long s = -7;
  for (const char* bad : {"1:2", "00:61:00", "00:00:60", "00:00:00", "", "a", "1-25:00:00", "01:00:00:00", "-01:00:00",
                          "1:00:0x", " 01:00:00", "1--1:00:00"}) {
    const std::string e = ParseWallTime(bad, &s);
    EXPECT_NE(e.find("spotsim: error: --time '" + std::string(bad) + "'"), std::string::npos) << bad << " -> " << e;
  }
  EXPECT_EQ(s, -7);  // untouched on failure
}

TEST(Resources, MemoryInMegabytesMatchesHandComputedValues) {
  long long mb = 0;
  EXPECT_EQ(ParseMemory("500M", &mb), "");
  EXPECT_EQ(mb, 500);
  EXPECT_EQ(ParseMemory("4G", &mb), "");
  EXPECT_EQ(mb, 4096);
  EXPECT_EQ(ParseMemory("2", &mb), "");  // Slurm's default unit is M
  EXPECT_EQ(mb, 2);
  EXPECT_EQ(ParseMemory("1500K", &mb), "");
  EXPECT_EQ(mb, 2);  // rounded up
  EXPECT_EQ(ParseMemory("1t", &mb), "");
  EXPECT_EQ(mb, 1024 * 1024);
}

TEST(Resources, BadMemoryIsRefused) {
  long long mb = 0;
  for (const char* bad : {"0", "0G", "2GB", "-1", "", "G", "lots", "1.5G", "99999999999999T"}) {
    EXPECT_NE(ParseMemory(bad, &mb).find("--mem"), std::string::npos) << bad;
  }
}

TEST(Resources, CountsAndPartitionsAreChecked) {
  int v = 0;
  EXPECT_EQ(ParseShardCount("4", &v), "");
  EXPECT_EQ(v, 4);
  EXPECT_NE(ParseShardCount("0", &v), "");
  EXPECT_NE(ParseShardCount("-1", &v), "");
  EXPECT_NE(ParseShardCount("100001", &v), "");
  EXPECT_NE(ParseCpusPerTask("0", &v), "");
  EXPECT_EQ(ParseCpusPerTask("8", &v), "");
  EXPECT_EQ(v, 8);
  EXPECT_EQ(CheckPartition("gpu_a100-long.1"), "");
  for (const char* bad : {"", "-p", "a b", "a;b", "x$(y)", "p'"}) EXPECT_NE(CheckPartition(bad), "") << bad;
}

TEST(JobScripts, ShellQuoteSurvivesQuotesAndSpaces) {
  EXPECT_EQ(ShellQuote("a b"), "'a b'");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  // bash gives the word back unchanged.
  const std::string word = "x 'y' $HOME \"z\"";
  CommandResult r = RunCommand({"bash", "-c", "printf %s " + ShellQuote(word)});
  EXPECT_EQ(r.out, word);
}

TEST(JobScripts, ArrayScriptRunsShardIWithResumeAndAbsolutePaths) {
  JobLayout l;
  l.spotsim = "/opt/spot/bin/spotsim";
  l.scenario_file = "/data/my scen.yaml";
  l.out_dir = "/scratch/c1";
  l.name = "paper";
  l.shards = 8;
  l.cpus_per_task = 3;
  l.time = "01:00:00";
  l.methods = "spot,sogm";
  const std::string s = ArrayScript(l);
  for (const char* want : {"#SBATCH --array=0-7\n", "#SBATCH --cpus-per-task=3\n", "#SBATCH --time=01:00:00\n",
                           "#SBATCH --output=/scratch/c1/slurm/logs/array-%A_%a.out\n", "--shard \"$I/8\"",
                           "--out '/scratch/c1/parts'/\"$I\"", "--resume", "--jobs \"$JOBS\"", "JOBS=${SLURM_CPUS_PER_TASK:-3}",
                           "exec '/opt/spot/bin/spotsim' run --scenario '/data/my scen.yaml' --method 'spot,sogm'"}) {
    EXPECT_NE(s.find(want), std::string::npos) << want << "\n" << s;
  }
  EXPECT_EQ(s.find("--mem"), std::string::npos);
  const std::string m = MergeScript(l);
  EXPECT_NE(m.find("merge '/scratch/c1/parts/0' '/scratch/c1/parts/1'"), std::string::npos) << m;
  EXPECT_NE(m.find("'/scratch/c1/parts/7' --out '/scratch/c1'"), std::string::npos) << m;
  EXPECT_EQ(m.find("parts/8"), std::string::npos);
}

// run's campaign flags and the further scheduler options reach every task and job script.
TEST(JobScripts, RunFlagsAndSchedulerOptionsReachTheScripts) {
  JobLayout l;
  l.spotsim = "/b/spotsim";
  l.scenario_file = "/s.yaml";
  l.out_dir = "/c";
  l.name = "paper";
  l.shards = 2;
  l.trace = "failures";
  l.watchdog_s = "90";
  l.account = "proj7";
  l.qos = "long";
  l.sbatch_args = {"--constraint=avx2", "--comment=spot bench"};
  const std::string a = ArrayScript(l), m = MergeScript(l);
  for (const std::string& s : {a, m})
    for (const char* want : {"#SBATCH --account=proj7\n", "#SBATCH --qos=long\n", "#SBATCH --constraint=avx2\n",
                             "#SBATCH --comment=spot bench\n"})
      EXPECT_NE(s.find(want), std::string::npos) << want << "\n" << s;
  for (const char* want : {" --trace 'failures'", " --watchdog-s '90'", "--progress always"})
    EXPECT_NE(a.find(want), std::string::npos) << want << "\n" << a;
  EXPECT_EQ(a.find("--no-isolate"), std::string::npos);
  // The merge job: traces of the parts, the tables under scripts/run's names, the report.
  for (const char* want : {"'/c/parts'/$i/traces", "cp -R \"$t\"/. '/c/traces'/", "--format md > '/c/table.md.tmp'",
                           "--format latex > '/c/table.tex.tmp'", "--format csv > '/c/table.csv.tmp'",
                           "'/b/spotsim' report '/c' --max-clips 15"})
    EXPECT_NE(m.find(want), std::string::npos) << want << "\n" << m;
  EXPECT_EQ(m.find("tables.md"), std::string::npos);
}

}  // namespace
}  // namespace spot::cluster
