#include "spot/cli/methods_listing.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace spot::cli {

namespace {

bool Bounded(double x) { return std::isfinite(x) && std::abs(x) < 1e299; }

// "[lo, hi]", "[lo, inf)" ... ; "-" for an unbounded or non-numeric option.
std::string RangeText(const MethodOptionInfo& op) {
  if (op.type != "double" && op.type != "int") return "-";
  if (!Bounded(op.min) && !Bounded(op.max)) return "-";
  char buf[96];
  if (!Bounded(op.max)) std::snprintf(buf, sizeof buf, ">= %g", op.min);
  else if (!Bounded(op.min)) std::snprintf(buf, sizeof buf, "<= %g", op.max);
  else std::snprintf(buf, sizeof buf, "%g to %g", op.min, op.max);
  return buf;
}

std::string CapsText(const MethodInfo& m) {
  if (!m.has_caps) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "caps %g m/s, %g m/s^2", m.caps.max_speed_mps, m.caps.max_accel_mps2);
  return buf;
}

std::string Json(const std::vector<MethodInfo>& methods) {
  nlohmann::json a = nlohmann::json::array();
  for (const MethodInfo& m : methods) {
    nlohmann::json o = {{"name", m.name},
                        {"label", m.label.empty() ? m.name : m.label},
                        {"latex_label", m.latex_label.empty() ? m.name : m.latex_label},
                        {"paper_row", m.paper_row}};
    o["caps"] = m.has_caps ? nlohmann::json{{"max_speed_mps", m.caps.max_speed_mps}, {"max_accel_mps2", m.caps.max_accel_mps2}}
                           : nlohmann::json();
    nlohmann::json opts = nlohmann::json::array();
    for (const MethodOptionInfo& op : m.options) {
      nlohmann::json j = {{"name", op.name}, {"type", op.type}, {"default", op.default_value}, {"unit", op.unit}, {"doc", op.doc}};
      j["min"] = Bounded(op.min) ? nlohmann::json(op.min) : nlohmann::json();
      j["max"] = Bounded(op.max) ? nlohmann::json(op.max) : nlohmann::json();
      opts.push_back(std::move(j));
    }
    o["options"] = std::move(opts);
    a.push_back(std::move(o));
  }
  return a.dump(2) + "\n";
}

}  // namespace

std::vector<MethodInfo> NamesOnly(const std::vector<std::string>& names) {
  std::vector<MethodInfo> out;
  for (const std::string& n : names) {
    MethodInfo info;
    info.name = n;
    out.push_back(std::move(info));
  }
  return out;
}

std::string MethodsListing(const std::vector<MethodInfo>& methods, const std::string& format) {
  if (format == "json") return Json(methods);
  std::ostringstream o;
  const bool md = format == "md";
  for (const MethodInfo& m : methods) {
    const std::string caps = CapsText(m);
    const std::string label = m.label.empty() || m.label == m.name ? "" : "  \"" + m.label + "\"";
    if (md) {
      o << "### `" << m.name << "`" << (m.label.empty() || m.label == m.name ? "" : " " + m.label)
        << (caps.empty() ? "" : " (" + caps + ")") << "\n\n";
      if (m.options.empty()) {
        o << "No options.\n\n";
        continue;
      }
      o << "| option | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
      for (const MethodOptionInfo& op : m.options)
        o << "| `" << op.name << "` | " << op.type << " | " << op.default_value << " | " << op.unit << " | "
          << RangeText(op) << " | " << op.doc << " |\n";
      o << "\n";
    } else {
      o << m.name << (caps.empty() ? "" : "  (" + caps + ")") << label << "\n";
      for (const MethodOptionInfo& op : m.options) {
        const std::string range = RangeText(op);
        o << "  " << op.name << " (" << op.type << ", default " << op.default_value
          << (op.unit == "-" ? "" : " " + op.unit) << (range == "-" ? "" : ", " + range) << "): " << op.doc << "\n";
      }
    }
  }
  return o.str();
}

}  // namespace spot::cli
