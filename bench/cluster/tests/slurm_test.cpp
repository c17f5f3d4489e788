// `spotsim submit` on real Slurm daemons (scripts/slurm-local): the ctest fixture starts the
// cluster (SPOT_SLURM_DIR, SLURM_CONF in the environment); run by hand without them, the suite
// starts and stops its own. Nothing here is mocked: sbatch, squeue and scancel talk to
// slurmctld, and slurmd runs the array tasks and the merge job.
#include <cstdlib>
#include <chrono>
#include <filesystem>
#include <set>
#include <thread>

#include "test_support.hpp"

namespace spot::cluster {
namespace {

using namespace spot::cluster::testing;

class Slurm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (getenv("SLURM_CONF") && getenv("SPOT_SLURM_DIR")) return;
    own_cluster_ = MakeScratch("slurm-test-cluster");
    RemoveTree(own_cluster_);  // slurm-local start wants a new folder
    const CommandResult r = RunCommand({kSourceDir + "/scripts/slurm-local", "start", own_cluster_});
    ASSERT_EQ(r.status, 0) << r.err;
    setenv("SPOT_SLURM_DIR", own_cluster_.c_str(), 1);
    setenv("SLURM_CONF", (own_cluster_ + "/etc/slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    if (!own_cluster_.empty()) RunCommand({kSourceDir + "/scripts/slurm-local", "stop", own_cluster_});
  }
  void SetUp() override {
    const CommandResult ping = RunCommand({"scontrol", "ping"});
    ASSERT_EQ(ping.status, 0) << "the test cluster does not answer: " << ping.out << ping.err
                              << RunCommand({kSourceDir + "/scripts/slurm-local", "logs"}).err;
    scratch_ = MakeScratch("slurm");
    ASSERT_FALSE(scratch_.empty());
  }
  void TearDown() override {
    // Jobs of a failed test must not run into the next one.
    for (const std::string& id : submitted_) RunCommand({"scancel", id});
    RemoveTree(scratch_);
  }

  // `submit` with stdout lines "array ID LIST" / "merge ID ..."; records the ids for TearDown.
  CommandResult Submit(std::vector<std::string> args) {
    args.insert(args.begin(), "submit");
    CommandResult r = Spotsim(args);
    std::istringstream in(r.out);
    std::string kind, id;
    while (in >> kind >> id) {
      if (kind == "array" || kind == "merge") submitted_.push_back(id);
      in.ignore(1 << 20, '\n');
    }
    return r;
  }
  std::string JobId(const CommandResult& r, const std::string& kind) {
    std::istringstream in(r.out);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind(kind + " ", 0) == 0) return line.substr(kind.size() + 1, line.find(' ', kind.size() + 1) - kind.size() - 1);
    }
    return "";
  }
  CommandResult WaitStatus(const std::string& dir) { return Spotsim({"status", dir, "--wait", "--timeout-s", "400"}); }

  static std::string own_cluster_;
  std::string scratch_;
  std::vector<std::string> submitted_;
};
std::string Slurm::own_cluster_;

TEST_F(Slurm, SmokeArrayAndMergeJobEqualTheSingleProcessRun) {
  const std::vector<std::string> reference = ReferenceRun(kSmoke, {}, scratch_ + "/ref");
  ASSERT_EQ(reference.size(), 12u);
  const std::string dir = scratch_ + "/c";
  const CommandResult r = Submit({"--scenario", kSmoke, "--shards", "4", "--out", dir, "--time", "00:20:00"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string array = JobId(r, "array"), merge = JobId(r, "merge");
  ASSERT_FALSE(array.empty()) << r.out;
  ASSERT_FALSE(merge.empty()) << r.out;
  EXPECT_EQ(ReadText(dir + "/slurm/jobs.txt"), r.out);
  // The merge job waits for the array.
  const CommandResult dep = RunCommand({"scontrol", "show", "job", merge});
  EXPECT_NE(dep.out.find("afterok:" + array), std::string::npos) << dep.out;
  const CommandResult s = WaitStatus(dir);
  ASSERT_EQ(s.status, 0) << s.err << s.out;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NE(StatusLine(s.out, i).find("3/3"), std::string::npos) << s.out;
    EXPECT_NE(StatusLine(s.out, i).find("COMPLETED (job " + array + "_" + std::to_string(i) + ")"), std::string::npos) << s.out;
  }
  EXPECT_NE(s.out.find("merge: COMPLETED (job " + merge + ")"), std::string::npos) << s.out;
  ExpectMergedEquals(dir, reference);
  EXPECT_TRUE(Exists(dir + "/slurm/logs/array-" + array + "_3.err"));
  EXPECT_NE(ReadText(dir + "/slurm/logs/merge-" + merge + ".out").find("|"), std::string::npos);  // table printed
  const std::string json = ReadText(dir + "/slurm/submit.json");
  for (const std::string& key : {"\"array_job\": \"" + array + "\"", "\"merge_job\": \"" + merge + "\"",
                                std::string("\"time\": \"00:20:00\""), std::string("\"time_s\": 1200")}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  }
}

TEST_F(Slurm, CancelledTaskShowsIncompleteAndResumeCompletesItExactly) {
  const std::vector<std::string> reference = ReferenceRun(kPaper, kPaperFlags, scratch_ + "/ref");
  ASSERT_EQ(reference.size(), 4u);
  const std::string dir = scratch_ + "/c";
  std::vector<std::string> args = {"--scenario", kPaper, "--shards", "4", "--out", dir};
  args.insert(args.end(), kPaperFlags.begin(), kPaperFlags.end());
  // The partition is down while the array is submitted, so shard 1 cannot start (and finish) before
  // scancel reaches it: cancelling a running task raced a fast trial on an idle machine.
  std::string partition = RunCommand({"sinfo", "-h", "-o", "%P"}).out;
  partition = partition.substr(0, partition.find_first_of("*\n"));
  ASSERT_FALSE(partition.empty());
  struct PartitionUp {
    std::string name;
    ~PartitionUp() { RunCommand({"scontrol", "update", "partitionname=" + name, "state=UP"}); }
  } up{partition};
  ASSERT_EQ(RunCommand({"scontrol", "update", "partitionname=" + partition, "state=DOWN"}).status, 0);
  CommandResult r = Submit(args);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string array = JobId(r, "array");
  const std::string task = array + "_1";
  // Holding one pending task splits it into its own job record, so squeue keeps it as CANCELLED.
  ASSERT_EQ(RunCommand({"scontrol", "hold", task}).status, 0);
  ASSERT_EQ(RunCommand({"scancel", task}).status, 0);
  ASSERT_EQ(RunCommand({"scontrol", "update", "partitionname=" + partition, "state=UP"}).status, 0);
  r = WaitStatus(dir);
  EXPECT_EQ(r.status, 1) << "the campaign ended incomplete: --wait fails\n" << r.err << r.out;
  EXPECT_NE(r.err.find("ended incomplete"), std::string::npos) << r.err;
  ASSERT_NE(StatusLine(r.out, 1).find("0/1"), std::string::npos)
      << "task " << task << " finished before scancel reached it; rerun\n" << r.out;
  EXPECT_NE(StatusLine(r.out, 1).find("CANCELLED"), std::string::npos) << r.out;
  EXPECT_NE(StatusLine(r.out, 0).find("1/1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 of 4 shards incomplete"), std::string::npos) << r.out;
  EXPECT_FALSE(Exists(dir + "/trials.csv")) << "merged although a task was cancelled";

  // Everything but the folder comes from DIR/slurm/submit.json.
  const std::vector<std::string> resume = {"--out", dir, "--resume"};
  r = Submit(resume);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string again = JobId(r, "array");
  EXPECT_NE(r.out.find("array " + again + " 1\n"), std::string::npos) << "only shard 1 is resubmitted: " << r.out;
  r = WaitStatus(dir);
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  EXPECT_NE(StatusLine(r.out, 1).find("COMPLETED (job " + again + "_1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("total: 4/4 trials, 0 of 4 shards incomplete"), std::string::npos) << r.out;
  ExpectMergedEquals(dir, reference);
  r = Submit(resume);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("nothing to resubmit"), std::string::npos) << r.out;
}

// `submit --trace failures`: the merged campaign has exactly the failed trials' traces, the
// tables under scripts/run's names and the report; the task logs hold progress lines; a generic
// sbatch option reaches the jobs.
TEST_F(Slurm, TraceFailuresCampaignEndsWithTheFailedTracesTablesAndReport) {
  const std::string dir = scratch_ + "/c";
  const CommandResult r = Submit({"--scenario", kPaper, "--method", "straight", "--obstacles", "0,30", "--trials", "3",
                                  "--shards", "3", "--out", dir, "--trace", "failures", "--sbatch-arg=--comment=spot-bench"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string array = JobId(r, "array"), merge = JobId(r, "merge");
  EXPECT_NE(RunCommand({"scontrol", "show", "job", merge}).out.find("Comment=spot-bench"), std::string::npos);
  const CommandResult s = WaitStatus(dir);
  ASSERT_EQ(s.status, 0) << s.err << s.out;
  std::set<std::string> failed, traces;
  std::vector<bench::TrialRecord> rows;
  std::string e;
  ASSERT_TRUE(campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e)) << e;
  ASSERT_EQ(rows.size(), 6u);
  for (const bench::TrialRecord& row : rows)
    if (row.outcome != bench::Outcome::kSuccess)
      failed.insert(row.method + "-" + std::to_string(row.obstacles) + "-" + std::to_string(row.trial) + ".jsonl");
  ASSERT_FALSE(failed.empty()) << "straight should fail at 30 obstacles";
  for (const auto& de : std::filesystem::directory_iterator(dir + "/traces")) traces.insert(de.path().filename().string());
  EXPECT_EQ(traces, failed);
  for (const char* f : {"/table.md", "/table.tex", "/table.csv"}) EXPECT_TRUE(Exists(dir + f)) << f;
#ifdef SPOT_HAVE_REPORT
  EXPECT_TRUE(Exists(dir + "/report/index.html"));
  const std::string page = ReadText(dir + "/report/index.html");
  for (const std::string& t : failed)
    EXPECT_NE(page.find(t.substr(0, t.size() - 6) + ".jsonl"), std::string::npos) << "the report links the trace " << t;
#else
  // Built without the renderer: the merge job warns that the report failed, and the rest stands.
  EXPECT_FALSE(Exists(dir + "/report/index.html"));
#endif
  // A progress line per 5 % in each task's log.
  for (int i = 0; i < 3; ++i) {
    const std::string log = ReadText(dir + "/slurm/logs/array-" + array + "_" + std::to_string(i) + ".err");
    EXPECT_NE(log.find("spotsim: 2/2 trials"), std::string::npos) << log;
  }
}

TEST_F(Slurm, DryRunScriptsPassSbatchTestOnlyAndSubmitNothing) {
  const std::string dir = scratch_ + "/c";
  const std::string before = RunCommand({"squeue", "-h", "-t", "all", "-o", "%i"}).out;
  const CommandResult r = Submit({"--scenario", kSmoke, "--shards", "3", "--out", dir, "--dry-run", "--time",
                                  "0-00:10:00", "--mem", "100M", "--partition", "debug", "--cpus-per-task", "2"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(Exists(dir + "/slurm/jobs.txt"));
  EXPECT_EQ(RunCommand({"squeue", "-h", "-t", "all", "-o", "%i"}).out, before);
  for (const char* script : {"/slurm/array.sbatch", "/slurm/merge.sbatch"}) {
    const CommandResult t = RunCommand({"sbatch", "--test-only", dir + script});
    EXPECT_EQ(t.status, 0) << script << ": " << t.err;
    EXPECT_NE(t.err.find("to start at"), std::string::npos) << t.err;
  }
  // A later real submit into the dry run's folder is allowed.
  const CommandResult real = Submit({"--scenario", kSmoke, "--shards", "3", "--out", dir});
  ASSERT_EQ(real.status, 0) << real.err;
  EXPECT_EQ(WaitStatus(dir).status, 0);
  EXPECT_TRUE(Exists(dir + "/table.md"));
}

TEST_F(Slurm, ResourcesTheClusterCannotGiveExitTwoAndWriteNothing) {
  const std::string dir = scratch_ + "/c";
  for (const std::vector<std::string>& flags : std::vector<std::vector<std::string>>{
           {"--partition", "nosuch"}, {"--mem", "100T"}, {"--cpus-per-task", "1000"}, {"--time", "1:2"}, {"--shards", "0"}}) {
    std::vector<std::string> args = {"--scenario", kSmoke, "--out", dir};
    if (flags[0] != "--shards") args.insert(args.end(), {"--shards", "4"});
    args.insert(args.end(), flags.begin(), flags.end());
    const CommandResult r = Submit(args);
    EXPECT_EQ(r.status, 2) << flags[0] << " " << flags[1] << ": " << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
    EXPECT_FALSE(Exists(dir)) << flags[0];
  }
}

}  // namespace
}  // namespace spot::cluster
