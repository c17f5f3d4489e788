// spotsim: the front end wired to the closed loop (bench/loop: RunTrial and the method registry).
#include "spot/cli/spotsim.hpp"
#include "spot/loop/method_registry.hpp"

int main(int argc, char** argv) {
  spot::cli::CliHooks hooks;
  // One registry for the whole process; forked trial processes inherit it.
  const spot::loop::MethodRegistry registry = spot::loop::BuiltinMethods();
  hooks.method_names = registry.names();
  hooks.check_method = [&registry](const spot::scenario::MethodSpec& m) { return registry.check(m); };
  // Declared caps at each method's defaults (`table` flags flown maxima above 1.15x these).
  for (const std::string& name : registry.names()) {
    spot::DynamicLimits caps;
    spot::cli::MethodInfo info;
    info.name = name;
    if (registry.caps(spot::scenario::MethodSpec{name, {}, {}}, &caps)) {
      hooks.method_caps[name] = caps;
      info.has_caps = true;
      info.caps = caps;
    }
    for (const spot::loop::OptionDecl& d : registry.find(name)->options)
      info.options.push_back({d.name, spot::loop::to_string(d.type), d.unit, d.default_value, d.doc});
    hooks.methods.push_back(std::move(info));
  }
  hooks.run_trial = [&registry](const spot::bench::TrialConfig& config) {
    spot::bench::TrialConfig c = config;
    c.methods = &registry;
    return spot::bench::RunTrial(c);
  };
  return spot::cli::SpotsimMain(argc, argv, hooks);
}
