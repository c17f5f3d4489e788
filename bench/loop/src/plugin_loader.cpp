#include "spot/loop/plugin_loader.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>

#include "spot/core/plugin.hpp"

namespace spot::loop {
namespace {

// Collects what spotbench_register offers; checked only after it returns, so that a plugin that
// throws halfway registers nothing.
class CollectingRegistrar final : public PluginRegistrar {
 public:
  void add(MethodDescriptor descriptor) override { offered.push_back(std::move(descriptor)); }
  std::vector<MethodDescriptor> offered;
};

// True when the file starts with the ELF magic (dlerror's text for a non-library varies).
bool LooksLikeElf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  return in.gcount() == 4 && magic[0] == 0x7f && magic[1] == 'E' && magic[2] == 'L' && magic[3] == 'F';
}

}  // namespace

bool HashFile(const std::string& path, std::string* hash, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot read " + path;
    return false;
  }
  std::uint64_t h = 1469598103934665603ULL;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ULL;
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  *hash = text;
  return true;
}

std::string LoadPlugin(const std::string& path, MethodRegistry* registry, PluginInfo* info) {
  const std::string where = "plugin " + path + ": ";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return where + "no such file";
  if (!S_ISREG(st.st_mode)) return where + "not a regular file";
  if (!LooksLikeElf(path)) return where + "not a shared library (no ELF header)";
  PluginInfo out;
  out.path = path;
  char resolved[PATH_MAX];
  out.absolute_path = ::realpath(path.c_str(), resolved) ? resolved : path;
  std::string error;
  if (!HashFile(path, &out.file_hash, &error)) return where + error;
  // dlopen needs a slash to take the path as a file rather than a library name to search.
  const std::string open_path = out.absolute_path;
  void* handle = ::dlopen(open_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = ::dlerror();
    return where + "cannot load it as a shared library: " + (why ? why : "unknown dlopen error");
  }
  // From here on the library stays loaded (its code may already be referenced by static
  // destructors of its own); a refused plugin only leaves an unused mapping.
  using AbiFn = int (*)();
  using RegisterFn = void (*)(PluginRegistrar*);
  auto* abi = reinterpret_cast<AbiFn>(::dlsym(handle, "spotbench_plugin_abi_version"));
  auto* reg = reinterpret_cast<RegisterFn>(::dlsym(handle, "spotbench_register"));
  if (!abi || !reg)
    return where + "missing entry point " + (abi ? "spotbench_register" : "spotbench_plugin_abi_version") +
           " (define it with SPOTBENCH_PLUGIN from spot/core/plugin.hpp)";
  const int version = abi();
  if (version != kPluginAbiVersion)
    return where + "ABI version " + std::to_string(version) + ", this spotsim expects " +
           std::to_string(kPluginAbiVersion) + " (rebuild it against this SpotBench)";
  CollectingRegistrar collect;
  try {
    reg(&collect);
  } catch (const std::exception& e) {
    return where + "spotbench_register threw: " + e.what();
  } catch (...) {
    return where + "spotbench_register threw";
  }
  if (collect.offered.empty()) return where + "registered no method";
  // Check all before adding any: a refused plugin adds nothing.
  MethodRegistry trial = *registry;
  for (MethodDescriptor& d : collect.offered) {
    const std::string name = d.name;
    const std::string why = trial.add_new(std::move(d));
    if (!why.empty()) return where + why;
    out.methods.push_back(name);
  }
  *registry = std::move(trial);
  *info = std::move(out);
  return "";
}

}  // namespace spot::loop
