// The entry point of a planner plugin: a shared library built against the installed SpotBench
// package that `spotsim run --plugin PATH.so` loads (README "Add your own planner"). The library
// defines both functions below with C linkage, usually through SPOTBENCH_PLUGIN:
//
//   SPOTBENCH_PLUGIN(registrar) { registrar->add(MyMethod()); }
//
// spotsim dlopens it (RTLD_NOW | RTLD_LOCAL), refuses it unless spotbench_plugin_abi_version()
// equals the kPluginAbiVersion spotsim was built with, then calls spotbench_register once; every
// descriptor handed to add() is checked (CheckDescriptor, no name clash) before anything runs.
// Only MethodDescriptor values and the Planner objects their factories make cross the boundary:
// plugin and spotsim must be built by the same compiler and standard library (same C++ ABI). The
// library stays loaded for the whole process.
#pragma once

#include "spot/core/method_descriptor.hpp"

namespace spot {

// Raised whenever a type that crosses the boundary (MethodDescriptor, OptionDecl, PlannerContext,
// PlanRequest, PlanResult, Planner) changes layout or meaning.
inline constexpr int kPluginAbiVersion = 1;

// What a plugin registers its methods with (implemented by spotsim).
class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  // Offer one method. Checked after spotbench_register returns; a bad one refuses the plugin.
  virtual void add(MethodDescriptor descriptor) = 0;
};

}  // namespace spot

// Visible even when the plugin hides its other symbols (-fvisibility=hidden, as the example does).
#define SPOTBENCH_PLUGIN_EXPORT __attribute__((visibility("default")))

extern "C" {
// The ABI version the plugin was built with (kPluginAbiVersion of its headers).
SPOTBENCH_PLUGIN_EXPORT int spotbench_plugin_abi_version();
// Registers the plugin's methods.
SPOTBENCH_PLUGIN_EXPORT void spotbench_register(spot::PluginRegistrar* registrar);
}

// Defines both entry points; the body registers methods with `registrar_name`.
#define SPOTBENCH_PLUGIN(registrar_name)                                       \
  extern "C" int spotbench_plugin_abi_version() { return spot::kPluginAbiVersion; } \
  extern "C" void spotbench_register(spot::PluginRegistrar* registrar_name)
