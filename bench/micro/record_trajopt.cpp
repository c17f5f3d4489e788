// spot_record_trajopt: record OptimizeInCorridor problems from real closed-loop trials.
//
//   spot_record_trajopt SCENARIO OUT [--obstacles N] [--max-trials N] [--per-method N]
//
// Flies trials 0, 1, ... of `spot` and `super-5` at N obstacles (default 30) of SCENARIO (its
// campaign seed and trial seeds, as a campaign would), each method until it has at least
// --per-method problems or has flown --max-trials trials (default 6), with an observer on every corridor
// optimisation (SPOT: its path and backup trajectories; SUPER: its exploratory trajectories, flown
// with the fixed-duration optimisers, free_durations and supers_backup false: the corridor optimiser
// whose backends these problems compare; SUPER's own exploratory optimiser is not observed), then
// keeps per method N problems (default 40) evenly spread over the recorded sequence and writes them
// to OUT (recorded_problems.hpp). Exit 2 on bad arguments or scenario, 1 when a trial cannot run.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "recorded_problems.hpp"
#include "spot/bench/trial.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/spot/spot_planner.hpp"
#include "spot/super/super_planner.hpp"

namespace {

using namespace spot;
using bench_micro::RecordedProblem;

// The sink every observer of one method appends to.
TrajOptObserver Recorder(std::vector<RecordedProblem>* sink, const std::string& method) {
  return [sink, method](const TrajOptProblem& p, const TrajOptResult& r) {
    sink->push_back({method, p, r.status, r.evaluations, r.cost});
  };
}

// The built-in registry with `spot` and `super-5` rebuilt to carry the observers (method defaults
// only: the recorder ignores per-method options; the scenario reaches the planners through their
// PlannerContext, as in every trial).
loop::MethodRegistry RecordingMethods(std::vector<RecordedProblem>* spot_sink,
                                      std::vector<RecordedProblem>* super_sink) {
  loop::MethodRegistry r = loop::BuiltinMethods();
  MethodDescriptor spot_method = *r.find("spot");
  spot_method.factory = [spot_sink](const OptionValues&) {
    SpotOptions opt;
    opt.trajectory.optimizer.observer = Recorder(spot_sink, "spot");
    opt.backup.trajectory.optimizer.observer = Recorder(spot_sink, "spot");
    return std::unique_ptr<Planner>(std::make_unique<SpotPlanner>(opt));
  };
  r.add(spot_method);
  MethodDescriptor super_method = *r.find("super-5");
  super_method.factory = [super_sink](const OptionValues&) {
    super::SuperOptions opt = super::Super5Options();
    opt.free_durations = opt.supers_backup = false;  // the corridor optimiser's problems (see top)
    opt.trajopt_observer = Recorder(super_sink, "super-5");
    return std::unique_ptr<Planner>(std::make_unique<super::SuperPlanner>(opt));
  };
  r.add(super_method);
  return r;
}

// `count` problems evenly spread over `all` (all of them when there are fewer).
std::vector<RecordedProblem> Spread(const std::vector<RecordedProblem>& all, int count) {
  if (static_cast<int>(all.size()) <= count) return all;
  std::vector<RecordedProblem> out;
  for (int k = 0; k < count; ++k) out.push_back(all[all.size() * static_cast<std::size_t>(k) / count]);
  return out;
}

bool ParseCount(const char* text, int lo, int hi, int* out) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (!end || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

int Usage(const char* message) {
  std::fprintf(stderr,
               "spot_record_trajopt: error: %s\n"
               "usage: spot_record_trajopt SCENARIO OUT [--obstacles N] [--max-trials N] [--per-method N]\n",
               message);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  int obstacles = 30, max_trials = 6, per_method = 40;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    int* target = a == "--obstacles" ? &obstacles : a == "--max-trials" ? &max_trials : a == "--per-method" ? &per_method : nullptr;
    if (target) {
      if (i + 1 >= argc || !ParseCount(argv[++i], 1, 100000, target)) return Usage(("bad value for " + a).c_str());
    } else if (!a.empty() && a[0] == '-') {
      return Usage(("unknown option " + a).c_str());
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 2) return Usage("need SCENARIO and OUT");
  const scenario::LoadResult loaded = scenario::LoadScenarioFile(positional[0]);
  if (!loaded.ok()) {
    for (const Diagnostic& d : loaded.errors) std::fprintf(stderr, "%s\n", FormatDiagnostic(d).c_str());
    return 2;
  }
  const scenario::ScenarioSpec& spec = loaded.spec;
  std::vector<RecordedProblem> spot_all, super_all;
  const loop::MethodRegistry methods = RecordingMethods(&spot_all, &super_all);
  for (const char* method : {"spot", "super-5"}) {
    const std::vector<RecordedProblem>& sink = std::string(method) == "spot" ? spot_all : super_all;
    for (int trial = 0; trial < max_trials && static_cast<int>(sink.size()) < per_method; ++trial) {
      bench::TrialConfig c;
      c.scenario = &spec;
      c.method.name = method;
      c.obstacles = obstacles;
      c.trial = trial;
      c.seed = scenario::TrialSeed(spec.campaign.seed, spec.name, obstacles, trial);
      c.methods = &methods;
      std::string error;
      if (!scenario::TryGenerateWorld(spec, obstacles, c.seed, &c.world, &error)) {
        std::fprintf(stderr, "spot_record_trajopt: error: %s\n", error.c_str());
        return 1;
      }
      const bench::TrialRecord rec = bench::RunTrial(c);
      std::fprintf(stderr, "%s trial %d: %s, %zu spot and %zu super-5 problems so far\n", method, trial,
                   bench::to_string(rec.outcome), spot_all.size(), super_all.size());
    }
  }
  std::vector<RecordedProblem> kept = Spread(spot_all, per_method);
  for (RecordedProblem& p : Spread(super_all, per_method)) kept.push_back(std::move(p));
  std::ofstream out(positional[1], std::ios::binary);
  out << bench_micro::FormatRecordedProblems(kept);
  if (!out) {
    std::fprintf(stderr, "spot_record_trajopt: error: cannot write %s\n", positional[1].c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %zu problems to %s\n", kept.size(), positional[1].c_str());
  return 0;
}
