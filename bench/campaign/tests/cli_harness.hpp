// Running spotsim as a real process in tests (cli_test.cpp, robust_test.cpp): spawn with logs,
// wait, read the canonical rows of a result folder.
#pragma once

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"

namespace {

const char* const kSpotsim = SPOTSIM;
const char* const kFake = SPOTSIM_FAKE;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

inline std::string ReadFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

inline std::string TempDir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "/spotsim_" + name + "_" + std::to_string(::getpid());
  std::system(("rm -rf '" + d + "'").c_str());
  ::mkdir(d.c_str(), 0755);
  return d;
}

// Start binary with args; stdout/stderr into files under dir. Returns the pid.
inline pid_t Spawn(const std::string& binary, const std::vector<std::string>& args, const std::string& log_prefix,
            const std::string& env = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open((log_prefix + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open((log_prefix + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    if (!env.empty()) ::putenv(const_cast<char*>(env.c_str()));
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(binary.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

inline Result Wait(pid_t pid, const std::string& log_prefix) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadFile(log_prefix + ".out");
  r.err = ReadFile(log_prefix + ".err");
  return r;
}

inline Result RunTool(const std::string& binary, const std::vector<std::string>& args, const std::string& env = "") {
  static int counter = 0;
  const std::string log = ::testing::TempDir() + "/spotsim_log_" + std::to_string(::getpid()) + "_" +
                          std::to_string(counter++);
  return Wait(Spawn(binary, args, log, env), log);
}

inline std::string SourceFile(const std::string& rel) { return std::string(SPOT_SOURCE_DIR) + "/" + rel; }

// The canonical, deterministic content of DIR/trials.csv (wall-time columns blanked).
inline std::string Canonical(const std::string& dir) {
  std::vector<spot::bench::TrialRecord> rows;
  std::string e;
  long torn = 0;
  EXPECT_TRUE(spot::campaign::ReadTrialsCsv(dir + "/trials.csv", &rows, &e, &torn)) << e;
  EXPECT_EQ(torn, 0);
  spot::campaign::SortCanonical(&rows);
  std::string s;
  for (const auto& r : rows) s += spot::campaign::DeterministicRow(r);
  return s;
}

inline int CountRows(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

}  // namespace
