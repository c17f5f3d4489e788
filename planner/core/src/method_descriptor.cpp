#include "spot/core/method_descriptor.hpp"

#include <cmath>
#include <cstdio>
#include <set>

namespace spot {

const char* to_string(OptionType t) {
  switch (t) {
    case OptionType::kDouble: return "double";
    case OptionType::kInt: return "int";
    case OptionType::kBool: return "bool";
    case OptionType::kString: return "string";
  }
  return "unknown";
}

std::string OptionText(const OptionScalar& v) {
  if (const double* d = std::get_if<double>(&v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", *d);
    return buf;
  }
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

std::string UnitOfName(const std::string& name) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_mps3", "m/s^3"}, {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_deg", "deg"}, {"_hz", "Hz"}, {"_m", "m"}, {"_s", "s"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) return unit;
  }
  return "-";
}

namespace {

const char* HeldType(const OptionScalar& v) {
  if (std::holds_alternative<double>(v)) return "number";
  if (std::holds_alternative<bool>(v)) return "bool";
  return "string";
}

bool ValidName(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  for (char c : n)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_')) return false;
  return n[0] >= 'a' && n[0] <= 'z';
}

}  // namespace

std::string CheckOptionValue(const OptionDecl& decl, const OptionScalar& value) {
  const std::string want = std::string("must be ") + to_string(decl.type) + ", got ";
  switch (decl.type) {
    case OptionType::kBool:
      return std::holds_alternative<bool>(value) ? "" : want + HeldType(value);
    case OptionType::kString:
      return std::holds_alternative<std::string>(value) ? "" : want + HeldType(value);
    case OptionType::kDouble:
    case OptionType::kInt: break;
  }
  if (!std::holds_alternative<double>(value)) return want + HeldType(value);
  const double x = std::get<double>(value);
  if (!std::isfinite(x)) return want + "a non-finite number";
  if (decl.type == OptionType::kInt && (std::floor(x) != x || std::abs(x) >= 2e9)) return want + OptionText(value);
  if (x < decl.min || x > decl.max) {
    return "value " + OptionText(value) + " is outside [" + OptionText(decl.min) + ", " + OptionText(decl.max) + "]";
  }
  return "";
}

std::string CheckDescriptor(const MethodDescriptor& d) {
  if (!ValidName(d.name))
    return "method name '" + d.name + "' must be 1 to 64 of a-z, 0-9, '-', '_' starting with a letter";
  if (!d.factory) return "method '" + d.name + "' has no factory";
  if (d.paper_row < 0) return "method '" + d.name + "': paper_row must be >= 0";
  std::set<std::string> seen;
  for (const OptionDecl& o : d.options) {
    const std::string at = "method '" + d.name + "' option '" + o.name + "': ";
    if (!ValidName(o.name)) return at + "option names are a-z, 0-9, '-', '_' starting with a letter";
    if (!seen.insert(o.name).second) return at + "declared twice";
    if (!(o.min <= o.max)) return at + "min > max";
    const std::string bad = CheckOptionValue(o, o.default_value);
    if (!bad.empty()) return at + "default " + bad;
  }
  return "";
}

OptionValues ResolveOptions(const MethodDescriptor& d, const OptionValues& set) {
  OptionValues out;
  for (const OptionDecl& o : d.options) {
    auto it = set.find(o.name);
    out[o.name] = it == set.end() ? o.default_value : it->second;
  }
  return out;
}

}  // namespace spot
