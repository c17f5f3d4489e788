// The front end's method hooks (names, checks, `spotsim methods`, caps, the default campaign,
// resolved options, the table labels, plugin loading) filled from a method registry: the one
// bridge between spot::cli, which knows no method, and bench/loop's registry.
#pragma once

#include <vector>

#include "spot/cli/spotsim.hpp"
#include "spot/loop/method_registry.hpp"
#include "spot/loop/plugin_loader.hpp"

namespace spot::cli {

// Fill hooks' method fields from `registry` (which must outlive the hooks) and set the tables'
// labels (campaign::SetMethodLabels) from its descriptors.
void UseRegistry(const loop::MethodRegistry& registry, CliHooks* hooks);

// UseRegistry, plus hooks->load_plugins: loads each plugin into `registry` (loop::LoadPlugin),
// records it in `loaded` and refreshes the hooks. `registry`, `loaded` and `hooks` must outlive
// the run (the front end reads `hooks` again after a load).
void UseRegistryWithPlugins(loop::MethodRegistry* registry, std::vector<loop::PluginInfo>* loaded, CliHooks* hooks);

}  // namespace spot::cli
