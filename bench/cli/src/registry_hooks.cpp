#include "spot/cli/registry_hooks.hpp"

#include "spot/campaign/tables.hpp"

namespace spot::cli {

void UseRegistry(const loop::MethodRegistry& registry, CliHooks* hooks) {
  hooks->method_names = registry.names();
  hooks->default_methods = registry.paper_methods();
  hooks->check_method = [&registry](const scenario::MethodSpec& m) { return registry.check(m); };
  hooks->resolve_method = [&registry](const scenario::MethodSpec& m) {
    std::map<std::string, std::string> out;
    for (const auto& [k, v] : registry.resolve(m)) out[k] = OptionText(v);
    return out;
  };
  hooks->methods.clear();
  hooks->method_caps.clear();
  std::vector<campaign::MethodLabelInfo> labels;
  for (const std::string& name : registry.names()) {
    const MethodDescriptor& d = *registry.find(name);
    MethodInfo info;
    info.name = name;
    info.label = d.label;
    info.latex_label = d.latex_label;
    info.paper_row = d.paper_row;
    DynamicLimits caps;
    scenario::MethodSpec spec;
    spec.name = name;
    if (registry.caps(spec, &caps)) {
      hooks->method_caps[name] = caps;
      info.has_caps = true;
      info.caps = caps;
    }
    for (const OptionDecl& o : d.options)
      info.options.push_back({o.name, to_string(o.type), o.unit, OptionText(o.default_value), o.doc, o.min, o.max});
    hooks->methods.push_back(std::move(info));
    labels.push_back({d.name, d.label, d.latex_label, d.paper_row, d.paper_success_percent, d.paper_means});
  }
  campaign::SetMethodLabels(std::move(labels));
}

void UseRegistryWithPlugins(loop::MethodRegistry* registry, std::vector<loop::PluginInfo>* loaded, CliHooks* hooks) {
  UseRegistry(*registry, hooks);
  hooks->load_plugins = [registry, loaded, hooks](const std::vector<std::string>& paths, std::vector<std::string>* errors) {
    bool ok = true;
    for (const std::string& path : paths) {
      loop::PluginInfo info;
      std::string error;
      if (!loop::HashFile(path, &info.file_hash, &error)) {  // also: is it there at all
        errors->push_back(loop::LoadPlugin(path, registry, &info));
        ok = false;
        continue;
      }
      bool seen = false;
      for (const loop::PluginInfo& p : *loaded) seen = seen || p.file_hash == info.file_hash;
      if (seen) continue;  // the same file given twice (or by flag and file)
      error = loop::LoadPlugin(path, registry, &info);
      if (!error.empty()) {
        errors->push_back(error);
        ok = false;
        continue;
      }
      for (const std::string& m : info.methods) hooks->method_plugins[m] = {info.path, info.file_hash};
      loaded->push_back(std::move(info));
    }
    UseRegistry(*registry, hooks);  // leaves load_plugins (running now) and method_plugins alone
    return ok;
  };
}

}  // namespace spot::cli
