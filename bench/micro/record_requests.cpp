// spot_record_requests: record one real closed-loop trial's sequence of plan requests.
//
//   spot_record_requests SCENARIO METHOD OUT [--obstacles N] [--trial K] [--max-calls N] [--max-bytes B]
//
// Flies trial K (default 0) of METHOD (a built-in method, its defaults) at N obstacles (default 30)
// of SCENARIO, with the trial's seed as a campaign computes it, through the loop with a
// RequestRecorder (request_replay.hpp), and writes the requests to OUT (request_recording.hpp).
// The trace (`spotsim run --trace all`) cannot serve: it keeps every 10th scan's cloud (in floats)
// and not the active trajectory a request carries. --max-calls keeps the first N calls; --max-bytes
// (default 2000000) keeps the longest prefix of the calls whose file fits. It then replays the file
// through a fresh planner and says how many calls answered as in the trial (all of them on the
// build that recorded it: the recording is the trial's exact inputs). Exit 2 on bad arguments or
// scenario, 1 when the trial cannot run or the file cannot be written.
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "request_replay.hpp"
#include "spot/bench/number_text.hpp"
#include "spot/bench/trial.hpp"
#include "spot/loop/closed_loop.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"

namespace {

using namespace spot;

bool ParseCount(const char* text, int lo, int hi, int* out) {
  int v = 0;
  if (!bench::ParseInt(text, &v) || v < lo || v > hi) return false;
  *out = v;
  return true;
}

int Usage(const std::string& message) {
  std::fprintf(stderr,
               "spot_record_requests: error: %s\n"
               "usage: spot_record_requests SCENARIO METHOD OUT [--obstacles N] [--trial K] [--max-calls N] "
               "[--max-bytes B]\n",
               message.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  int obstacles = 30, trial = 0, max_calls = 0, max_bytes = 2000000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    int* target = a == "--obstacles"   ? &obstacles
                   : a == "--trial"     ? &trial
                   : a == "--max-calls" ? &max_calls
                   : a == "--max-bytes" ? &max_bytes
                                        : nullptr;
    if (target) {
      if (i + 1 >= argc || !ParseCount(argv[++i], 0, 1000000000, target)) return Usage("bad value for " + a);
    } else if (!a.empty() && a[0] == '-') {
      return Usage("unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 3) return Usage("need SCENARIO, METHOD and OUT");
  const scenario::LoadResult loaded = scenario::LoadScenarioFile(positional[0]);
  if (!loaded.ok()) {
    for (const Diagnostic& d : loaded.errors) std::fprintf(stderr, "%s\n", FormatDiagnostic(d).c_str());
    return 2;
  }
  const scenario::ScenarioSpec& spec = loaded.spec;
  const loop::MethodRegistry methods = loop::BuiltinMethods();
  bench::TrialConfig c;
  c.scenario = &spec;
  c.method.name = positional[1];
  const std::string invalid = methods.validate(c.method);
  if (!invalid.empty()) return Usage(invalid);
  c.obstacles = obstacles;
  c.trial = trial;
  c.seed = scenario::TrialSeed(spec.campaign.seed, spec.name, c.obstacles, c.trial);
  c.methods = &methods;
  std::string error;
  if (!scenario::TryGenerateWorld(spec, c.obstacles, c.seed, &c.world, &error)) {
    std::fprintf(stderr, "spot_record_requests: error: %s\n", error.c_str());
    return 1;
  }
  trace::RequestRecording rec;
  rec.scenario = spec.name;
  rec.method = c.method.name;
  rec.obstacles = c.obstacles;
  rec.trial = c.trial;
  rec.trial_seed = c.seed;
  bench_micro::RequestRecorder recorder(&rec, static_cast<std::size_t>(max_calls));
  const bench::TrialRecord outcome = loop::RunTrialObserved(c, {&recorder});
  std::fprintf(stderr, "%s trial %d at %d obstacles: %s, %ld plan calls, %zu recorded\n", rec.method.c_str(), c.trial,
               c.obstacles, bench::to_string(outcome.outcome), static_cast<long>(outcome.plan_calls), rec.calls.size());
  // The longest prefix whose file fits --max-bytes (shrunk in proportion, then call by call).
  std::string bytes = trace::EncodeRequestRecording(rec);
  while (bytes.size() > static_cast<std::size_t>(max_bytes) && !rec.calls.empty()) {
    const std::size_t keep = std::min(rec.calls.size() - 1,
                                      static_cast<std::size_t>(static_cast<double>(rec.calls.size()) *
                                                               static_cast<double>(max_bytes) / static_cast<double>(bytes.size())));
    rec.calls.resize(keep);
    rec.truncated = true;
    bytes = trace::EncodeRequestRecording(rec);
  }
  if (!trace::WriteRequestRecording(positional[2], rec, &error)) {
    std::fprintf(stderr, "spot_record_requests: error: %s\n", error.c_str());
    return 1;
  }
  // Read it back and replay it through a fresh planner.
  trace::RequestRecording back;
  if (!trace::ReadRequestRecording(positional[2], &back, &error)) {
    std::fprintf(stderr, "spot_record_requests: error: %s\n", error.c_str());
    return 1;
  }
  std::unique_ptr<Planner> planner = bench_micro::FreshPlanner(back, methods, &error);
  if (!planner) {
    std::fprintf(stderr, "spot_record_requests: error: %s\n", error.c_str());
    return 1;
  }
  const std::vector<bench_micro::ReplayedCall> replayed = bench_micro::Replay(back, planner.get(), true);
  std::size_t same = 0;
  for (std::size_t i = 0; i < replayed.size(); ++i) {
    const trace::RecordedCall& call = back.calls[i];
    same += replayed[i].result.status == call.status && replayed[i].result.mode == call.mode_after &&
            replayed[i].result.work == call.work;
  }
  std::map<std::string, int> modes;
  for (const bench_micro::ReplayedCall& r : replayed) ++modes[to_string(r.mode)];
  std::string mode_text;
  for (const auto& [mode, count] : modes) mode_text += " " + mode + " " + std::to_string(count);
  std::fprintf(stderr, "wrote %s: %zu calls%s, %zu bytes; calls by mode:%s; replay answers as the trial in %zu of %zu calls\n",
               positional[2].c_str(), back.calls.size(), back.truncated ? " (a prefix of the trial)" : "", bytes.size(),
               mode_text.c_str(), same, replayed.size());
  return 0;
}
