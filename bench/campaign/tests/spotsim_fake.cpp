// The spotsim front end driven by a fake trial function, for the runner's tests. Methods:
//   straight, fake  deterministic records from the seed (a few outcomes of each kind)
//   crash           segfaults          throw   throws std::runtime_error
//   nan             returns NaN        hang    never returns (the watchdog must fire)
// FAKE_SLEEP_MS (environment) makes each trial take that long, so a kill can land mid-campaign.
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "spot/cli/spotsim.hpp"

namespace {

spot::bench::TrialRecord FakeTrial(const spot::bench::TrialConfig& c) {
  if (const char* ms = std::getenv("FAKE_SLEEP_MS")) ::usleep(static_cast<useconds_t>(std::atoi(ms)) * 1000u);
  const std::string& m = c.method.name;
  if (m == "crash") {
    ::raise(SIGSEGV);
  }
  if (m == "throw") throw std::runtime_error("planner exploded at t = 3.2 s");
  if (m == "hang") {
    for (;;) ::pause();
  }
  spot::bench::TrialRecord r;
  const std::uint64_t s = c.seed;
  r.path_length_m = (c.world.goal - c.world.start).norm() + 0.01 * static_cast<double>(c.world.cylinders.size()) +
                    static_cast<double>(s % 1000) / 997.0;
  r.flight_time_s = 16.0 + static_cast<double>(s % 100) / 7.0;
  r.replans = static_cast<int>(s % 5);
  r.backups = static_cast<int>((s >> 8) % 3);
  r.min_clearance_m = 0.1 * static_cast<double>((s >> 16) % 10);
  r.plan_calls = 10;
  r.plan_ms_median = 1.5;
  r.plan_ms_max = 3.0;
  if (s % 5 == 0) {
    r.outcome = spot::bench::Outcome::kCollision;
    r.collision_with = spot::bench::CollisionWith::kDynamic;
    r.message = "hit cylinder 3, \"moving\"";
  } else if (s % 7 == 0) {
    r.outcome = spot::bench::Outcome::kTimeout;
  } else {
    r.outcome = spot::bench::Outcome::kSuccess;
  }
  if (m == "nan") r.path_length_m = std::nan("");
  if (!c.trace_path.empty()) {
    std::ofstream t(c.trace_path);
    t << "{\"type\": \"header\", \"method\": \"" << m << "\", \"seed\": " << s << "}\n";
    // The last line of every trace (the runner checks that a trace ends in it).
    t << "{\"type\": \"outcome\", \"outcome\": \"" << spot::bench::to_string(r.outcome) << "\"}\n";
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  spot::cli::CliHooks hooks;
  hooks.run_trial = FakeTrial;
  hooks.method_names = {"straight", "fake", "crash", "throw", "nan", "hang"};
  return spot::cli::SpotsimMain(argc, argv, hooks);
}
