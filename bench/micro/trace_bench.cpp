// The trace reader (spot::trace::ParseTrace) on a real 30-obstacle SPOT trace (paper.yaml, seed 1,
// trial 0), written once per process by a closed-loop trial with --trace; bytes/s reported.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "spot/bench/trial.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/scenario/scenario_io.hpp"
#include "spot/scenario/world_gen.hpp"
#include "spot/trace/trace_reader.hpp"

namespace {

const std::string& ThirtyObstacleTrace() {
  static const std::string text = [] {
    const spot::scenario::LoadResult sc = spot::scenario::LoadScenarioFile(SPOT_SOURCE_DIR "/scenarios/paper.yaml");
    if (!sc.ok()) throw std::runtime_error("paper.yaml does not load");
    const spot::loop::MethodRegistry registry = spot::loop::BuiltinMethods();
    spot::bench::TrialConfig c;
    c.scenario = &sc.spec;
    c.method.name = "spot";
    c.obstacles = 30;
    c.trial = 0;
    c.seed = spot::scenario::TrialSeed(1, sc.spec.name, 30, 0);
    c.world = spot::scenario::GenerateWorld(sc.spec, 30, c.seed);
    c.methods = &registry;
    c.trace_path = "/tmp/spot_micro_trace_" + std::to_string(::getpid()) + ".jsonl";
    spot::bench::RunTrial(c);
    std::ifstream in(c.trace_path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    ::unlink(c.trace_path.c_str());
    return s.str();
  }();
  return text;
}

void BM_TraceParse30(benchmark::State& state) {
  const std::string& text = ThirtyObstacleTrace();
  for (auto _ : state) {
    spot::trace::Trace t;
    spot::trace::TraceError e;
    if (!spot::trace::ParseTrace(text, "spot-30-0.jsonl", &t, &e)) state.SkipWithError(e.to_string().c_str());
    benchmark::DoNotOptimize(t.states.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
  state.counters["trace_MB"] = static_cast<double>(text.size()) / 1e6;
}
BENCHMARK(BM_TraceParse30)->Unit(benchmark::kMillisecond);

}  // namespace
