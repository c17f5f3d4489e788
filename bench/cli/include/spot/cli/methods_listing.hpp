// `spotsim methods`: every registered method (built-in or from a plugin) with its labels, paper
// row, declared caps and options, all from its descriptor.
#pragma once

#include <string>
#include <vector>

#include "spot/cli/spotsim.hpp"

namespace spot::cli {

// text (one line per option), md (README's methods list) or json (an array of objects: name,
// label, latex_label, paper_row, caps {max_speed_mps, max_accel_mps2} or null, options [{name,
// type, default, unit, min, max, doc}]; scripts/figures.py reads labels and the paper order).
std::string MethodsListing(const std::vector<MethodInfo>& methods, const std::string& format);

// MethodInfo with only a name, for hooks that know names only.
std::vector<MethodInfo> NamesOnly(const std::vector<std::string>& names);

}  // namespace spot::cli
