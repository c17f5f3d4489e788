// The front end's method hooks (names, checks, `spotsim methods`, caps, the default campaign,
// resolved options, the table labels) filled from a method registry: the one bridge between
// spot::cli, which knows no method, and bench/loop's registry.
#pragma once

#include "spot/cli/spotsim.hpp"
#include "spot/loop/method_registry.hpp"

namespace spot::cli {

// Fill hooks' method fields from `registry` (which must outlive the hooks) and set the tables'
// labels (campaign::SetMethodLabels) from its descriptors.
void UseRegistry(const loop::MethodRegistry& registry, CliHooks* hooks);

}  // namespace spot::cli
