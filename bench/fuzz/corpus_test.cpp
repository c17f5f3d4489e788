// Every committed fuzz input (bench/fuzz/corpus/<target>/, seeds and reproducers of past
// findings) replayed through the same entry points as the fuzzers: a crash or a sanitizer report
// (in the asan-ubsan lane) fails the suite, so a fixed finding stays fixed.
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_entries.hpp"

namespace {

std::vector<std::string> CorpusFiles(const std::string& target) {
  std::vector<std::string> files;
  const std::string dir = std::string(SPOT_FUZZ_CORPUS_DIR) + "/" + target;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      if (e->d_name[0] != '.') files.push_back(dir + "/" + e->d_name);
    }
    ::closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

void Replay(const std::string& target, void (*entry)(const std::uint8_t*, std::size_t)) {
  const std::vector<std::string> files = CorpusFiles(target);
  ASSERT_GE(files.size(), 3u) << "corpus/" << target << " lost its seeds";
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string bytes = ss.str();
    SCOPED_TRACE(f);
    entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
}

TEST(FuzzCorpus, ScenarioLoaderSurvivesEveryCorpusInput) { Replay("scenario", spot::fuzz::ScenarioText); }
TEST(FuzzCorpus, SweepExpansionSurvivesEveryCorpusInput) { Replay("sweep", spot::fuzz::SweepText); }
TEST(FuzzCorpus, YamlAliasesSurviveEveryCorpusInput) { Replay("yaml_aliases", spot::fuzz::YamlAliasText); }
TEST(FuzzCorpus, TraceReaderSurvivesEveryCorpusInput) { Replay("trace", spot::fuzz::TraceText); }
TEST(FuzzCorpus, TrialsCsvReaderSurvivesEveryCorpusInput) { Replay("trials_csv", spot::fuzz::TrialsCsvText); }
TEST(FuzzCorpus, ProcessReplyDecodingSurvivesEveryCorpusInput) { Replay("process_reply", spot::fuzz::ProcessReplyText); }
// Last: it moves the process into an empty temporary folder.
TEST(FuzzCorpus, SpotsimArgumentParsingSurvivesEveryCorpusInput) { Replay("spotsim_args", spot::fuzz::SpotsimArgs); }

}  // namespace
