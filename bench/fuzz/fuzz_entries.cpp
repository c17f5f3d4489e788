#include "fuzz_entries.hpp"

#include <unistd.h>

#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"
#include "spot/cli/registry_hooks.hpp"
#include "spot/cli/spotsim.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/trace/trace_reader.hpp"

namespace spot::fuzz {

void ScenarioText(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const scenario::LoadResult r = scenario::ParseScenarioText(text, "fuzz.yaml");
  for (const scenario::Diagnostic& d : r.errors) {
    const std::string line = scenario::FormatDiagnostic(d);
    if (line.rfind("fuzz.yaml:", 0) != 0 && line.find("error") == std::string::npos) std::abort();
  }
}

namespace {

// Every diagnostic of a scenario load is `fuzz.yaml:LINE:COL: error: ...` with LINE, COL >= 1.
void CheckDiagnostics(const scenario::LoadResult& r) {
  for (const scenario::Diagnostic& d : r.errors)
    if (d.mark.file != "fuzz.yaml" || d.mark.line < 1 || d.mark.column < 1) std::abort();
}

}  // namespace

void SweepText(const std::uint8_t* data, std::size_t size) {
  std::string body(reinterpret_cast<const char*>(data), size);
  std::string text =
      "name: fuzz\narena: {lo: [0, -8, 0], hi: [16, 8, 6]}\nstart: [0, 0, 1.5]\ngoal: [16, 0, 1.5]\n"
      "obstacles: {counts: [0]}\ncampaign:\n  methods: [straight]\n  trials: 1\n  sweep:\n";
  std::string line;
  for (char c : body + "\n") {
    if (c == '\n') {
      text += "    " + line + "\n";
      line.clear();
    } else {
      line += c;
    }
  }
  const scenario::LoadResult r = scenario::ParseScenarioText(text, "fuzz.yaml");
  CheckDiagnostics(r);
  if (!r.ok()) return;
  const std::vector<scenario::SweepCell>& cells = r.spec.campaign.cells;
  if (static_cast<long long>(cells.size()) > scenario::kMaxSweepCells) std::abort();
  std::vector<std::string> names;
  for (const scenario::SweepCell& c : cells) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  if (std::adjacent_find(names.begin(), names.end()) != names.end()) std::abort();  // a key twice
}

void YamlAliasText(const std::uint8_t* data, std::size_t size) {
  const std::string text = "_defs: [&n 1, &l [*n, *n, *n], &m {a: *l, b: *l}]\n" +
                           std::string(reinterpret_cast<const char*>(data), size);
  CheckDiagnostics(scenario::ParseScenarioText(text, "fuzz.yaml"));
}

void TraceText(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  trace::Trace t;
  trace::TraceError e;
  if (trace::ParseTrace(text, "fuzz.jsonl", &t, &e)) {
    for (double s : {-1.0, 0.0, 0.5, 1e9}) (void)trace::FrameAt(t, s);
  }
}

void TrialsCsvText(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    bench::TrialRecord r;
    std::string e;
    if (campaign::ParseTrialRow(text.substr(start, end - start), &r, &e)) {
      // What parses prints back to one line that parses, and prints the same again (a row the
      // benchmark rewrites, on resume or merge, is stable).
      bench::TrialRecord again;
      const std::string row = campaign::FormatTrialRow(r);
      if (row.find('\n') != row.size() - 1) std::abort();
      if (!campaign::ParseTrialRow(row.substr(0, row.size() - 1), &again, &e)) std::abort();
      if (campaign::FormatTrialRow(again) != row) std::abort();
    }
    start = end + 1;
  }
  static const std::string path = [] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp ? tmp : "/tmp") + "/spot_fuzz_trials_" + std::to_string(::getpid()) + ".csv";
  }();
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    std::vector<bench::TrialRecord> rows;
    std::string e;
    long torn = 0;
    (void)campaign::ReadTrialsCsv(path, &rows, &e, &torn);
    std::remove(path.c_str());
  }
}

namespace {

// Work in a fresh empty folder, so that a fuzzed --scenario or trace name finds nothing.
bool ChdirToEmptyTemp() {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = std::string(tmp ? tmp : "/tmp") + "/spot_fuzz_args_XXXXXX";
  return ::mkdtemp(dir.data()) != nullptr && ::chdir(dir.c_str()) == 0;
}

}  // namespace

void SpotsimArgs(const std::uint8_t* data, std::size_t size) {
  static const bool in_empty_dir = ChdirToEmptyTemp();
  if (!in_empty_dir) std::abort();
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args = {"spotsim"};
  std::size_t start = 0;
  while (start < text.size() && args.size() < 64) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string a = text.substr(start, end - start);
    if (a.find('/') == std::string::npos && a.find('\0') == std::string::npos) args.push_back(a);
    start = end + 1;
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  cli::CliHooks hooks;
  hooks.parse_only = true;
  static const loop::MethodRegistry registry = loop::BuiltinMethods();
  cli::UseRegistry(registry, &hooks);
  const int rc = cli::SpotsimMain(static_cast<int>(args.size()), argv.data(), hooks);
  if (rc != cli::kExitOk && rc != cli::kExitBadInput) std::abort();  // parsing never fails internally
}

}  // namespace spot::fuzz
