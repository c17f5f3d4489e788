// `spotsim submit` without a scheduler daemon: input checks, --scheduler local (including a
// submit killed mid-run and resumed), --scheduler parallel run by GNU parallel. Every sharded
// result is compared with a single-process `spotsim run` of the same campaign.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "test_support.hpp"

namespace spot::cluster {
namespace {

using namespace spot::cluster::testing;

class SubmitLocal : public ::testing::Test {
 protected:
  void SetUp() override {
    scratch_ = MakeScratch("submit");
    ASSERT_FALSE(scratch_.empty());
  }
  void TearDown() override { RemoveTree(scratch_); }
  std::string scratch_;
};

TEST_F(SubmitLocal, BadInputExitsTwoWithAClearMessageAndWritesNothing) {
  const std::string out = scratch_ + "/c";
  struct Case {
    std::vector<std::string> flags;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--shards", "0"}, "--shards '0'"},
      {{"--shards", "x"}, "--shards 'x'"},
      {{"--shards", "13"}, "only 12 trials"},
      {{"--shards", "4", "--time", "1:2"}, "--time '1:2'"},
      {{"--shards", "4", "--time", "25:61:00"}, "--time '25:61:00'"},
      {{"--shards", "4", "--mem", "2GB"}, "--mem '2GB'"},
      {{"--shards", "4", "--mem", "0"}, "--mem '0'"},
      {{"--shards", "4", "--cpus-per-task", "0"}, "--cpus-per-task '0'"},
      {{"--shards", "4", "--partition", "a b"}, "--partition 'a b'"},
      {{"--shards", "4", "--scheduler", "pbs"}, "--scheduler 'pbs'"},
      {{"--shards", "4", "--scheduler", "local", "--mem", "1G"}, "--mem applies to --scheduler slurm only"},
      {{"--shards", "4", "--scheduler", "slurm", "--concurrent", "2", "--dry-run"}, "--concurrent applies"},
      {{"--shards", "4", "--method", "strait"}, "unknown method 'strait'"},
      {{"--shards", "4", "--trials", "0"}, "--trials: '0'"},
      {{"--shards", "4", "--resume", "--scheduler", "local"}, "nothing was submitted"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"submit", "--scenario", kSmoke, "--out", out};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    const CommandResult r = Spotsim(args);
    EXPECT_EQ(r.status, 2) << c.message << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos);
    EXPECT_FALSE(Exists(out)) << c.message << ": wrote " << out;
  }
  // A malformed scenario: FILE:LINE:COL and nothing written.
  const std::string bad = scratch_ + "/bad.yaml";
  std::ofstream(bad) << "name: x\nnot_a_key: 1\n";
  const CommandResult r = Spotsim({"submit", "--scenario", bad, "--shards", "2", "--out", out, "--dry-run"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bad + ":2:"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(out));
  // status of a folder no submit made.
  const CommandResult st = Spotsim({"status", scratch_});
  EXPECT_EQ(st.status, 2);
  EXPECT_NE(st.err.find("is not a campaign made by `spotsim submit`"), std::string::npos) << st.err;
}

TEST_F(SubmitLocal, LocalShardsMergeToTheSingleProcessRunAndResumeRedoesOnlyTheDamagedPart) {
  const std::vector<std::string> reference = ReferenceRun(kSmoke, {}, scratch_ + "/ref");
  ASSERT_EQ(reference.size(), 12u);
  const std::string dir = scratch_ + "/c";
  CommandResult r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "local",
                             "--concurrent", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  ExpectMergedEquals(dir, reference);
  r = Spotsim({"status", dir});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("total: 12/12 trials, 0 of 4 shards incomplete"), std::string::npos) << r.out;
  // The record of how it was made.
  const std::string json = ReadText(dir + "/slurm/submit.json");
  for (const char* key : {"\"scheduler\": \"local\"", "\"shards\": 4", "\"concurrent\": 2", "\"scenario_file\": \"" SPOT_SOURCE_DIR "/scenarios/smoke.yaml\"",
                          "\"trials_total\": 12", "\"expected_per_shard\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }

  // Damage part 2 as a killed task would: one row lost, a torn line at the end.
  const std::string part = dir + "/parts/2/trials.csv";
  std::string text = ReadText(part);
  text.erase(text.rfind('\n', text.size() - 2) + 1);
  text += "smoke,straight,10,";
  std::ofstream(part, std::ios::trunc) << text;
  r = Spotsim({"status", dir});
  EXPECT_NE(StatusLine(r.out, 2).find("2/3"), std::string::npos) << r.out;
  EXPECT_NE(StatusLine(r.out, 2).find("incomplete"), std::string::npos) << r.out;
  EXPECT_NE(StatusLine(r.out, 1).find("3/3"), std::string::npos) << r.out;
  // The old merge is stale: --resume refuses until it is removed; a different campaign is refused.
  r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "local", "--resume"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("stale merge"), std::string::npos) << r.err;
  for (const char* f : {"/trials.csv", "/meta.json", "/table.md"}) ::unlink((dir + f).c_str());
  r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "local", "--resume", "--seed", "8"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--seed '8' (submitted: '')"), std::string::npos) << r.err;
  r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "local", "--resume"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("shard 2/4 started"), std::string::npos);
  EXPECT_EQ(r.err.find("shard 1/4 started"), std::string::npos) << "a complete shard ran again";
  ExpectMergedEquals(dir, reference);
  r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "local", "--resume"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("nothing to resubmit"), std::string::npos) << r.out;
}

TEST_F(SubmitLocal, KilledLocalSubmitLeavesIncompletePartsThatResumeCompletes) {
  const std::vector<std::string> reference = ReferenceRun(kPaper, kPaperFlags, scratch_ + "/ref");
  ASSERT_EQ(reference.size(), 4u);
  const std::string dir = scratch_ + "/c";
  std::vector<std::string> args = {kSpotsim, "submit", "--scenario", kPaper, "--shards", "4", "--out", dir,
                                   "--scheduler", "local", "--concurrent", "1"};
  args.insert(args.end(), kPaperFlags.begin(), kPaperFlags.end());
  const pid_t pid = SpawnLogged(args, scratch_ + "/submit.out", scratch_ + "/submit.err");
  ASSERT_GT(pid, 0);
  // Shard 0 (one spot trial) done, shard 1 started: kill the whole submit (its shards die with it).
  const auto t0 = std::chrono::steady_clock::now();
  while (!Exists(dir + "/parts/1/trials.csv")) {
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(300)) << ReadText(scratch_ + "/submit.err");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  int st = 0;
  WaitAny(&st);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  CommandResult r = Spotsim({"status", dir});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(StatusLine(r.out, 0).find("1/1"), std::string::npos) << r.out;
  EXPECT_NE(StatusLine(r.out, 1).find("0/1"), std::string::npos) << r.out;
  EXPECT_NE(StatusLine(r.out, 3).find("missing"), std::string::npos) << r.out;
  EXPECT_FALSE(Exists(dir + "/trials.csv"));
  std::vector<std::string> resume = {"submit", "--scenario", kPaper, "--shards", "4", "--out", dir, "--scheduler", "local", "--resume"};
  resume.insert(resume.end(), kPaperFlags.begin(), kPaperFlags.end());
  // While another submit holds the campaign, a second one refuses (it would run the same shards).
  const int lock = ::open((dir + "/slurm/submit.lock").c_str(), O_WRONLY | O_CREAT, 0644);
  ASSERT_GE(lock, 0);
  ASSERT_EQ(::flock(lock, LOCK_EX), 0);
  r = Spotsim(resume);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("another `spotsim submit` is working on"), std::string::npos) << r.err;
  ::close(lock);
  r = Spotsim(resume);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("shard 0/4 started"), std::string::npos) << "the complete shard ran again";
  ExpectMergedEquals(dir, reference);
}

TEST_F(SubmitLocal, ParallelJobListRunByGnuParallelMergesToTheSingleProcessRun) {
  const std::vector<std::string> reference = ReferenceRun(kSmoke, {}, scratch_ + "/ref");
  const std::string dir = scratch_ + "/c";
  CommandResult r = Spotsim({"submit", "--scenario", kSmoke, "--shards", "4", "--out", dir, "--scheduler", "parallel",
                             "--concurrent", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string jobs = ReadText(dir + "/slurm/jobs.parallel");
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 4) << jobs;
  EXPECT_FALSE(Exists(dir + "/trials.csv"));  // only written, not run
  r = RunCommand({"bash", dir + "/slurm/parallel.sh"});
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  ExpectMergedEquals(dir, reference);
  EXPECT_TRUE(Exists(dir + "/slurm/parallel.joblog"));
}

}  // namespace
}  // namespace spot::cluster
