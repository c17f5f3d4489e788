// The spotsim front end with two cheap methods whose outcomes are fixed functions of the trial
// seed, so that two of them disagree on known trials (the compare tests' campaigns):
//   base  success unless seed % 3 == 0 (then a dynamic collision)
//   alt   success unless seed % 4 == 0 (then a timeout); path length base's + (seed % 7) / 10
#include "spot/cli/spotsim.hpp"

namespace {

spot::bench::TrialRecord PairsTrial(const spot::bench::TrialConfig& c) {
  spot::bench::TrialRecord r;
  const std::uint64_t s = c.seed;
  const bool alt = c.method.name == "alt";
  r.path_length_m = 16.0 + static_cast<double>(s % 1000) / 1000.0 + (alt ? static_cast<double>(s % 7) / 10.0 : 0.0);
  r.flight_time_s = 18.0 + static_cast<double>(s % 100) / 10.0;
  r.replans = static_cast<int>(s % 5) + (alt ? 1 : 0);
  r.backups = static_cast<int>((s >> 8) % 3);
  r.plan_calls = 10;
  r.outcome = spot::bench::Outcome::kSuccess;
  if (!alt && s % 3 == 0) {
    r.outcome = spot::bench::Outcome::kCollision;
    r.collision_with = spot::bench::CollisionWith::kDynamic;
  } else if (alt && s % 4 == 0) {
    r.outcome = spot::bench::Outcome::kTimeout;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  spot::cli::CliHooks hooks;
  hooks.run_trial = PairsTrial;
  hooks.method_names = {"base", "alt", "straight"};
  return spot::cli::SpotsimMain(argc, argv, hooks);
}
