// Process-planner methods through the real binary (`spotsim run`): the Python example flies the same
// worlds as a built-in method under the same rules, a hostile planner is an error row while the
// campaign goes on with nothing of it left running, a command that cannot run is exit 2 at its
// FILE:LINE:COL with nothing written.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"

namespace {

const std::string kSource = SPOT_SOURCE_DIR;

struct ShellResult {
  int status = -1;
  std::string out;
};

ShellResult Shell(const std::string& cmd) {
  ShellResult r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string Dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/process_method_" + name;
  Shell("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

// trials.csv through the project's reader.
std::vector<spot::bench::TrialRecord> Rows(const std::string& path) {
  std::vector<spot::bench::TrialRecord> rows;
  std::string error;
  EXPECT_TRUE(spot::campaign::ReadTrialsCsv(path, &rows, &error)) << error;
  return rows;
}

std::string Scenario(const std::string& dir, const std::string& method_entry) {
  const std::string path = dir + "/s.yaml";
  std::ofstream(path) << "name: paper\nobstacles: {counts: [10]}\ncampaign:\n  methods:\n    - straight\n    - "
                      << method_entry << "\n  trials: 2\n  seed: 1\n";
  return path;
}

TEST(ProcessMethod, PythonExampleFliesTheBuiltInMethodsWorldsUnderTheirRules) {
  const std::string d = Dir("example");
  const std::string s = Scenario(d, "{name: wait-or-go, label: \"wait or go\", command: [python3, " + kSource +
                                        "/examples/process/wait_or_go.py], caps: {speed_mps: 1.0, accel_mps2: 2.0}}");
  const ShellResult r = Shell(std::string(SPOTSIM) + " run --scenario " + s + " --out " + d + "/o --jobs 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rows = Rows(d + "/o/trials.csv");
  ASSERT_EQ(rows.size(), 4u);
  std::map<int, std::uint64_t> seed_of;
  int process_rows = 0;
  for (const auto& row : rows) {
    if (row.method == "straight") seed_of[row.trial] = row.seed;
  }
  for (const auto& row : rows) {
    if (row.method != "wait-or-go") continue;
    ++process_rows;
    EXPECT_EQ(row.seed, seed_of.at(row.trial));  // the same worlds
    EXPECT_NE(row.outcome, spot::bench::Outcome::kError) << row.message;
    EXPECT_EQ(row.message.find("above"), std::string::npos) << row.message;  // within its caps
    EXPECT_LE(row.max_speed_mps, 1.3);  // flown: the cap plus tracking ripple
  }
  EXPECT_EQ(process_rows, 2);
  const ShellResult table = Shell(std::string(SPOTSIM) + " table " + d + "/o");
  ASSERT_EQ(table.status, 0) << table.out;
  EXPECT_NE(table.out.find("wait-or-go"), std::string::npos) << table.out;
}

TEST(ProcessMethod, AHostilePlannerIsAnErrorRowAndLeavesNoProcessBehind) {
  const std::string d = Dir("hostile");
  const std::string s = Scenario(d, "{name: hostile, command: [python3, " + kSource +
                                        "/bench/process/tests/hostile/hostile.py, exit_mid_trial], caps: {speed_mps: 1, "
                                        "accel_mps2: 2}}");
  const ShellResult r = Shell(std::string(SPOTSIM) + " run --scenario " + s + " --out " + d + "/o --jobs 2");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto rows = Rows(d + "/o/trials.csv");
  ASSERT_EQ(rows.size(), 4u);  // the campaign went on
  for (const auto& row : rows) {
    if (row.method != "hostile") continue;
    EXPECT_EQ(row.outcome, spot::bench::Outcome::kError);
    EXPECT_NE(row.message.find("exited with status 4"), std::string::npos) << row.message;
  }
  EXPECT_NE(Shell("pgrep -f 'hostile[.]py exit_mid_trial'").status, 0) << "a hostile planner process survived";
}

TEST(ProcessMethod, ACommandThatCannotRunIsExit2AtItsLineBeforeAnythingIsWritten) {
  const std::string d = Dir("missing");
  const std::string s = Scenario(d, "{name: nope, command: [./no-such-planner], caps: {speed_mps: 1, accel_mps2: 2}}");
  const ShellResult r = Shell(std::string(SPOTSIM) + " run --scenario " + s + " --out " + d + "/o");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(s + ":6:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not found"), std::string::npos) << r.out;
  EXPECT_NE(Shell("test -e " + d + "/o").status, 0) << "something was written";
  const std::string t = Scenario(d, "{name: nocaps, command: [python3]}");
  const ShellResult v = Shell(std::string(SPOTSIM) + " validate " + t);
  EXPECT_EQ(v.status, 2) << v.out;
  EXPECT_NE(v.out.find("declares its caps"), std::string::npos) << v.out;
}

}  // namespace
