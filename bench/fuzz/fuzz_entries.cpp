#include "fuzz_entries.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "spot/campaign/csv.hpp"
#include "spot/cli/registry_hooks.hpp"
#include "spot/cli/spotsim.hpp"
#include "spot/process/protocol.hpp"

#include <nlohmann/json.hpp>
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

void ProcessReplyText(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string line(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      process::HelloReply reply;
      std::string e;
      if (process::DecodeHelloReply(line, &reply, &e) &&
          (reply.protocol != process::kProtocolVersion || reply.name.empty()))
        std::abort();
      break;
    }
    case 1: {
      PlanRequest request;
      request.t_now_s = 2.45;
      request.start.t_s = 2.5;
      request.start.p = Vec3(1.0, -2.0, 1.5);
      request.start.v = Vec3(0.5, 0.0, 0.0);
      request.start.a = Vec3(0.0, 0.25, 0.0);
      PlanResult result;
      std::string e;
      if (!process::DecodePlanReply(line, request, &result, &e)) break;
      const PiecewisePolynomial& tr = result.trajectory;
      // What was decoded, against the JSON read here: the status, the modes, the pieces.
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object()) std::abort();
      const std::string status = j["status"].get<std::string>();
      const PlanStatus expected = status == "keep"      ? PlanStatus::kKeepTrajectory
                                  : status == "no_path" ? PlanStatus::kNoSolution
                                  : status == "error"   ? PlanStatus::kError
                                                        : PlanStatus::kNewTrajectory;
      if (result.status != expected || (expected == PlanStatus::kNewTrajectory && status != "new_trajectory"))
        std::abort();
      if (result.mode_switches.size() != (j.contains("modes") ? j["modes"].size() : 0)) std::abort();
      if (result.status != PlanStatus::kNewTrajectory) {
        if (!tr.empty()) std::abort();
        break;
      }
      if (tr.empty() || !tr.all_finite()) std::abort();
      if (!(std::abs(tr.t_begin() - request.start.t_s) <= 1e-6)) std::abort();
      if (!((tr.position(tr.t_begin()) - request.start.p).norm() <= 1e-3)) std::abort();
      const std::vector<double>& b = tr.breaks();
      for (std::size_t i = 1; i < b.size(); ++i)
        if (!(b[i] > b[i - 1])) std::abort();
      if (j.contains("trajectory")) {
        // Breaks as given; piece i's coefficients row-major (x, then y, then z, lowest power first).
        const nlohmann::json& jb = j["trajectory"]["breaks"];
        const nlohmann::json& jc = j["trajectory"]["coeffs"];
        if (b.size() != jb.size() || tr.coeffs().size() != jc.size()) std::abort();
        for (std::size_t i = 0; i < b.size(); ++i)
          if (b[i] != jb[i].get<double>()) std::abort();
        for (std::size_t i = 0; i < jc.size(); ++i) {
          const PiecewisePolynomial::Coeffs& c = tr.coeffs()[i];
          if (static_cast<std::size_t>(c.size()) != jc[i].size()) std::abort();
          for (Eigen::Index r = 0; r < 3; ++r)
            for (Eigen::Index k = 0; k < c.cols(); ++k)
              if (c(r, k) != jc[i][static_cast<std::size_t>(r * c.cols() + k)].get<double>()) std::abort();
        }
      } else {
        // A piece per gap between waypoints, starting at the waypoint's time, position and velocity.
        const nlohmann::json& w = j["waypoints"];
        if (b.size() != w.size() || tr.coeffs().size() + 1 != w.size()) std::abort();
        for (std::size_t i = 0; i < w.size(); ++i) {
          if (b[i] != w[i]["t"].get<double>()) std::abort();
          if (i + 1 == w.size()) break;
          const PiecewisePolynomial::Coeffs& c = tr.coeffs()[i];
          for (Eigen::Index r = 0; r < 3; ++r) {
            if (c(r, 0) != w[i]["p"][static_cast<std::size_t>(r)].get<double>() ||
                c(r, 1) != w[i]["v"][static_cast<std::size_t>(r)].get<double>())
              std::abort();
          }
        }
      }
      break;
    }
    default: {
      std::vector<Vec3> points;
      if (!process::DecodeF32Base64(line, &points)) break;
      // Floats widened to double and narrowed back keep their bits, but for a signalling NaN
      // (quietened on the way): those print back differently.
      const bool nan = std::any_of(points.begin(), points.end(), [](const Vec3& p) { return p.hasNaN(); });
      if (!nan && process::EncodeF32Base64(points) != line) std::abort();
      break;
    }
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
