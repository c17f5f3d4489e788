// Planner plugins (spot/core/plugin.hpp): load a shared library and add its methods to a
// MethodRegistry. Every check happens here, before a run writes anything: the file exists, it is a
// shared library, it has both entry points, its ABI version is this binary's, and each of its
// descriptors is well formed and new (MethodRegistry::add_new). A refused plugin adds nothing.
#pragma once

#include <string>
#include <vector>

#include "spot/loop/method_registry.hpp"

namespace spot::loop {

// A loaded plugin as recorded in meta.json.
struct PluginInfo {
  // The path as given and as an absolute path.
  std::string path, absolute_path;
  // FNV-1a 64 of the file's bytes (16 hex digits): a rebuilt plugin has another one.
  std::string file_hash;
  // The methods it registered, in its order.
  std::vector<std::string> methods;
};

// FNV-1a 64 of a file's bytes as 16 hex digits; false (and *error) when it cannot be read.
bool HashFile(const std::string& path, std::string* hash, std::string* error);

// Loads the plugin at `path` (RTLD_NOW | RTLD_LOCAL; never unloaded) and registers its methods in
// `registry`. Empty when loaded (and *info filled), else the reason ("PATH: ..."), with nothing
// registered.
std::string LoadPlugin(const std::string& path, MethodRegistry* registry, PluginInfo* info);

}  // namespace spot::loop
