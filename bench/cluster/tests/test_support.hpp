// Helpers of the cluster tests: run spotsim, compare trials.csv files on their deterministic
// columns (wall_s, plan_ms_median, plan_ms_max aside), make scratch folders.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"
#include "spot/cluster/process.hpp"

namespace spot::cluster::testing {

inline const std::string kSpotsim = SPOTSIM;
inline const std::string kSourceDir = SPOT_SOURCE_DIR;
inline const std::string kSmoke = kSourceDir + "/scenarios/smoke.yaml";
inline const std::string kPaper = kSourceDir + "/scenarios/paper.yaml";
// The paper campaign of the tests: spot and sogm at 10 obstacles, 2 trials each (4 trials).
inline const std::vector<std::string> kPaperFlags = {"--method", "spot,sogm", "--obstacles", "10", "--trials", "2"};

inline CommandResult Spotsim(std::vector<std::string> args) {
  args.insert(args.begin(), kSpotsim);
  return RunCommand(args);
}

inline bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

inline std::string ReadText(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh scratch folder (removed by the caller's TearDown via RemoveTree).
inline std::string MakeScratch(const std::string& tag) {
  std::string tmpl = (getenv("TMPDIR") ? std::string(getenv("TMPDIR")) : std::string("/tmp")) + "/spot-" + tag + ".XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const char* d = ::mkdtemp(buf.data());
  return d ? std::string(d) : std::string();
}

inline void RemoveTree(const std::string& dir) {
  if (dir.size() > 5) RunCommand({"rm", "-rf", "--", dir});
}

// The rows of a trials.csv with the wall-time columns blanked, in file order.
inline std::vector<std::string> DeterministicRows(const std::string& csv) {
  std::vector<bench::TrialRecord> rows;
  std::string e;
  EXPECT_TRUE(campaign::ReadTrialsCsv(csv, &rows, &e)) << e;
  std::vector<std::string> out;
  for (const bench::TrialRecord& r : rows) out.push_back(campaign::DeterministicRow(r));
  return out;
}

// The single-process run of a campaign, the oracle of every sharded one.
inline std::vector<std::string> ReferenceRun(const std::string& scenario, const std::vector<std::string>& flags,
                                             const std::string& out) {
  std::vector<std::string> args = {"run", "--scenario", scenario, "--out", out, "--jobs", "2", "--progress", "never"};
  args.insert(args.end(), flags.begin(), flags.end());
  const CommandResult r = Spotsim(args);
  EXPECT_EQ(r.status, 0) << r.err;
  return DeterministicRows(out + "/trials.csv");
}

// The merged campaign equals the reference, and `table` ran on it.
inline void ExpectMergedEquals(const std::string& dir, const std::vector<std::string>& reference) {
  ASSERT_TRUE(Exists(dir + "/trials.csv")) << dir << ": not merged";
  EXPECT_EQ(DeterministicRows(dir + "/trials.csv"), reference);
  ASSERT_TRUE(Exists(dir + "/table.md")) << "table did not run";
  const CommandResult t = Spotsim({"table", dir});
  EXPECT_EQ(t.status, 0);
  EXPECT_EQ(ReadText(dir + "/table.md"), t.out);
  EXPECT_NE(t.out.find("|"), std::string::npos);
}

// The `spotsim status` line of shard i ("i  done/expected  part  state").
inline std::string StatusLine(const std::string& status_out, int shard) {
  std::istringstream in(status_out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string first;
    w >> first;
    if (first == std::to_string(shard)) return line;
  }
  return "";
}

}  // namespace spot::cluster::testing
