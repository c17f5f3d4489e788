// spotsim: the front end wired to the closed loop (bench/loop: RunTrial and the method registry).
#include "spot/cli/spotsim.hpp"

int main(int argc, char** argv) {
  spot::cli::CliHooks hooks;
  // Until bench/loop lands this binary validates and tabulates but cannot fly trials.
  hooks.method_names = {"spot", "spot-nobackup", "sogm", "super-1", "super-5", "straight"};
  return spot::cli::SpotsimMain(argc, argv, hooks);
}
