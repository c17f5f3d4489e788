#include "spot/campaign/merge.hpp"

#include <sys/stat.h>

#include <fstream>
#include <map>
#include <sstream>

#include "spot/campaign/csv.hpp"
#include "spot/campaign/meta.hpp"

namespace spot::campaign {

namespace {

bool Exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int MergeResults(const std::vector<std::string>& inputs, const std::string& out_dir, int* rows_written,
                 std::string* error) {
  if (inputs.empty()) {
    *error = "spotsim: error: merge: no input folder";
    return 2;
  }
  if (out_dir.empty()) {
    *error = "spotsim: error: merge: --out is required";
    return 2;
  }
  if (Exists(out_dir + "/trials.csv")) {
    *error = "spotsim: error: " + out_dir + "/trials.csv exists; merge into a new folder";
    return 2;
  }
  std::vector<bench::TrialRecord> all;
  std::map<std::string, std::pair<std::string, std::string>> seen;  // key -> (input, deterministic row)
  std::string scenario;
  for (const std::string& dir : inputs) {
    std::vector<bench::TrialRecord> rows;
    long torn = 0;
    if (!ReadTrialsCsv(dir + "/trials.csv", &rows, error, &torn)) {
      *error = "spotsim: error: merge: " + *error;
      return 2;
    }
    if (torn > 0) {
      *error = "spotsim: error: merge: " + dir + "/trials.csv ends in a torn row (an interrupted run): "
               "finish it with `spotsim run ... --resume` first";
      return 2;
    }
    for (bench::TrialRecord& r : rows) {
      if (scenario.empty()) scenario = r.scenario;
      if (r.scenario != scenario) {
        *error = "spotsim: error: merge: " + dir + " holds scenario '" + r.scenario + "' but another input holds '" +
                 scenario + "'";
        return 2;
      }
      const std::string key = TrialKeyString(r.method, r.obstacles, r.trial, r.cell);
      const std::string det = DeterministicRow(r);
      auto [it, inserted] = seen.emplace(key, std::make_pair(dir, det));
      if (!inserted) {
        *error = "spotsim: error: merge: trial " + key + " is in both " + it->second.first + " and " + dir +
                 (it->second.second == det ? " (duplicate)" : " with different results (conflict)");
        return 2;
      }
      all.push_back(std::move(r));
    }
  }
  SortCanonical(&all);
  if (::mkdir(out_dir.c_str(), 0755) != 0 && !Exists(out_dir)) {
    *error = "spotsim: error: merge: cannot create " + out_dir;
    return 1;
  }
  if (!WriteTrialsCsvAtomic(out_dir + "/trials.csv", all, error)) return 1;
  std::ostringstream j;
  j << "{\n  \"tool\": \"spotsim merge\",\n  \"sources\": [";
  for (std::size_t i = 0; i < inputs.size(); ++i) j << (i ? ", " : "") << JsonString(inputs[i]);
  j << "],\n  \"rows\": " << all.size() << ",\n  \"git_revision\": " << JsonString(GitRevision())
    << ",\n  \"host\": " << JsonString(HostName()) << ",\n  \"end_utc\": " << JsonString(UtcNow())
    << ",\n  \"source_meta\": [";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    std::string m = ReadAll(inputs[i] + "/meta.json");
    while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
    j << (i ? ",\n" : "\n") << (m.empty() ? "null" : m);
  }
  j << "\n  ]\n}\n";
  if (!WriteFileAtomic(out_dir + "/meta.json", j.str(), error)) return 1;
  if (rows_written) *rows_written = static_cast<int>(all.size());
  return 0;
}

}  // namespace spot::campaign
