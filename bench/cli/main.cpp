// spotsim: the front end wired to the closed loop (bench/loop: RunTrial and the method registry).
#include "spot/cli/registry_hooks.hpp"
#include "spot/cli/spotsim.hpp"
#include "spot/loop/method_registry.hpp"

int main(int argc, char** argv) {
  spot::cli::CliHooks hooks;
  // One registry for the whole process (plugins add to it before anything runs); forked trial
  // processes inherit it.
  spot::loop::MethodRegistry registry = spot::loop::BuiltinMethods();
  std::vector<spot::loop::PluginInfo> plugins;
  spot::cli::UseRegistryWithPlugins(&registry, &plugins, &hooks);
  hooks.run_trial = [&registry](const spot::bench::TrialConfig& config) {
    spot::bench::TrialConfig c = config;
    c.methods = &registry;
    return spot::bench::RunTrial(c);
  };
  return spot::cli::SpotsimMain(argc, argv, hooks);
}
