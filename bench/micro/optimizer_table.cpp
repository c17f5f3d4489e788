// spot_optimizer_table: the three L-BFGS backends side by side on the recorded problems.
//
//   spot_optimizer_table [--problems FILE]                 markdown table on stdout
//   spot_optimizer_table [--problems FILE] --only METHOD BACKEND
//                                                          solve only those (for callgrind)
//
// Per method and backend: problems solved (status success), cost evaluations (mean, max), final
// cost relative to the best of the three backends on the same problem (median, max, and how many
// are more than 1 % above it), the largest corridor violation and speed / acceleration excess over
// the caps on 1 ms samples (MeasureSolve), and how many solves leave the corridor by more than 1 cm
// where the NLopt solve of the same problem succeeds inside it. Exit 2 on bad arguments, 1 on an unreadable
// problem file.
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "recorded_problems.hpp"
#include "spot/bench/median.hpp"

namespace {

using namespace spot;
using bench_micro::SolveFigures;

constexpr LbfgsBackend kBackends[] = {LbfgsBackend::kNlopt, LbfgsBackend::kLiblbfgs, LbfgsBackend::kLbfgspp};


int Usage(const char* message) {
  std::fprintf(stderr,
               "spot_optimizer_table: error: %s\n"
               "usage: spot_optimizer_table [--problems FILE] [--only METHOD BACKEND]\n",
               message);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = bench_micro::RecordedProblemsPath(SPOT_SOURCE_DIR);
  std::string only_method;
  LbfgsBackend only_backend = LbfgsBackend::kNlopt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--problems" && i + 1 < argc) {
      path = argv[++i];
    } else if (a == "--only" && i + 2 < argc) {
      only_method = argv[++i];
      const std::optional<LbfgsBackend> named = LbfgsBackendNamed(argv[++i]);
      if (!named) return Usage("unknown backend (nlopt, liblbfgs, lbfgspp)");
      only_backend = *named;
    } else {
      return Usage(("unexpected argument " + a).c_str());
    }
  }
  std::vector<bench_micro::RecordedProblem> problems;
  std::string error;
  if (!bench_micro::ReadRecordedProblems(path, &problems, &error)) {
    std::fprintf(stderr, "spot_optimizer_table: error: %s\n", error.c_str());
    return 1;
  }
  if (!only_method.empty()) {
    int solved = 0, n = 0;
    long evaluations = 0;
    for (const bench_micro::RecordedProblem& rp : problems) {
      if (rp.method != only_method) continue;
      TrajOptProblem p = rp.problem;
      p.options.backend = only_backend;
      const TrajOptResult r = OptimizeInCorridor(p);
      ++n;
      solved += r.status == TrajOptStatus::kSuccess ? 1 : 0;
      evaluations += r.evaluations;
    }
    if (n == 0) return Usage("no recorded problems of that method");
    std::printf("%s %s: %d problems, %d solved, %ld evaluations\n", only_method.c_str(), to_string(only_backend), n,
                solved, evaluations);
    return 0;
  }
  // figures[method][backend] in problem order.
  std::map<std::string, std::vector<std::vector<SolveFigures>>> figures;
  for (const bench_micro::RecordedProblem& rp : problems) {
    std::vector<SolveFigures> row;
    for (LbfgsBackend b : kBackends) {
      TrajOptProblem p = rp.problem;
      p.options.backend = b;
      row.push_back(bench_micro::MeasureSolve(p, OptimizeInCorridor(p)));
    }
    figures[rp.method].push_back(row);
  }
  std::printf(
      "| method | backend | problems | solved | evals mean | evals max | cost / best median | cost / best max | "
      "> 1 %% above best | corridor viol. max [m] | out > 1 cm (NLopt ok inside) | speed over max [m/s] | "
      "accel over max [m/s^2] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [method, rows] : figures) {
    for (std::size_t b = 0; b < std::size(kBackends); ++b) {
      int solved = 0, above = 0, out_extra = 0, eval_max = 0;
      double eval_sum = 0.0, ratio_max = 0.0, viol_max = -1e300, speed_over = 0.0, accel_over = 0.0;
      std::vector<double> ratios;
      for (const std::vector<SolveFigures>& row : rows) {
        const SolveFigures& f = row[b];
        double best = 1e300;
        for (const SolveFigures& g : row)
          if (g.success) best = std::min(best, g.cost);
        solved += f.success ? 1 : 0;
        eval_sum += f.evaluations;
        eval_max = std::max(eval_max, f.evaluations);
        if (f.success && best < 1e300) {
          const double ratio = best > 0.0 ? f.cost / best : 1.0;
          ratios.push_back(ratio);
          ratio_max = std::max(ratio_max, ratio);
          above += ratio > 1.01 ? 1 : 0;
        }
        viol_max = std::max(viol_max, f.corridor_violation_m);
        out_extra += f.corridor_violation_m > 0.01 && row[0].success && row[0].corridor_violation_m <= 0.01 ? 1 : 0;
        speed_over = std::max(speed_over, f.speed_over_mps);
        accel_over = std::max(accel_over, f.accel_over_mps2);
      }
      std::printf("| %s | %s | %zu | %d | %.1f | %d | %.4f | %.4f | %d | %.4f | %d | %.4f | %.4f |\n", method.c_str(),
                  to_string(kBackends[b]), rows.size(), solved, eval_sum / static_cast<double>(rows.size()), eval_max,
                  bench::Median(ratios), ratio_max, above, viol_max, out_extra, speed_over, accel_over);
    }
  }
  return 0;
}
