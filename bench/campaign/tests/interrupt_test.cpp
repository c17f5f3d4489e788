// SIGINT and SIGTERM of `spotsim run` say how far it got and how to go on: the count printed is
// the rows in trials.csv, and the printed command finishes the campaign.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/interrupt_hint.hpp"

namespace {

std::string Slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(InterruptHint, ResumeCommandQuotesAndAppendsResumeOnce) {
  EXPECT_EQ(spot::campaign::ResumeCommand({"spotsim", "run", "--out", "a b", "--method", "it's"}),
            "spotsim run --out 'a b' --method 'it'\\''s' --resume");
  EXPECT_EQ(spot::campaign::ResumeCommand({"spotsim", "run", "--resume", "--out", "x"}), "spotsim run --resume --out x");
}

// Interrupt a slow campaign with `sig`; its stderr and out folder.
void Interrupt(int sig, const std::string& dir) {
  const std::string sc = dir + "/s.yaml";
  std::ofstream(sc) << "name: interrupted\nobstacles: {counts: [5]}\ncampaign: {methods: [fake], trials: 30, seed: 4}\n";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int e = ::open((dir + "/err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(e, 2);
    ::setenv("FAKE_SLEEP_MS", "100", 1);
    std::vector<std::string> a = {SPOTSIM_FAKE, "run", "--scenario", sc, "--jobs", "2", "--progress", "never",
                                  "--out", dir + "/o"};
    std::vector<char*> argv;
    for (auto& x : a) argv.push_back(x.data());
    argv.push_back(nullptr);
    ::execv(SPOTSIM_FAKE, argv.data());
    ::_exit(127);
  }
  ::usleep(900000);
  ::kill(pid, sig);
  int st = 0;
  ::waitpid(pid, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == sig) << "the signal keeps its meaning for the caller";
}

void ExpectHintAndResume(int sig, const std::string& tag) {
  const std::string dir = ::testing::TempDir() + "/interrupt_" + tag + "_" + std::to_string(::getpid());
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  Interrupt(sig, dir);
  const std::string err = Slurp(dir + "/err");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("spotsim: interrupted: (\\d+) of 30 trials done; continue with: (.*)\n")))
      << err;
  EXPECT_EQ(std::regex_search(err.substr(static_cast<std::size_t>(m.position(0) + m.length(0))), std::regex("interrupted")), false)
      << "said once (not by the trial children): " << err;
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  long torn = 0;
  ASSERT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/o/trials.csv", &rows, &e, &torn)) << e;
  EXPECT_EQ(std::stoi(m[1]), static_cast<int>(rows.size()));
  EXPECT_GT(rows.size(), 0u);
  EXPECT_LT(rows.size(), 30u);
  const std::string cmd = m[2];
  ASSERT_EQ(cmd.substr(cmd.size() - 8), "--resume");
  ASSERT_EQ(std::system((cmd + " 2>/dev/null").c_str()), 0) << cmd;
  rows.clear();
  ASSERT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/o/trials.csv", &rows, &e)) << e;
  EXPECT_EQ(rows.size(), 30u);
}

TEST(InterruptHint, SigintSaysHowFarAndHowToContinue) { ExpectHintAndResume(SIGINT, "int"); }
TEST(InterruptHint, SigtermSaysHowFarAndHowToContinue) { ExpectHintAndResume(SIGTERM, "term"); }

}  // namespace
