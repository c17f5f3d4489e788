// YAML -> ScenarioSpec with exhaustive validation.
//
// Why a hand-written walker rather than yaml-cpp's `as<T>()`: as<T>() throws on the first bad
// value, has no notion of unknown keys, and yaml-cpp silently keeps one of two duplicate keys.
// The walker visits every key of every map, so all problems of a file come out in one run, each
// with the mark (line, column) of the node that is wrong.
#include "spot/scenario/scenario_io.hpp"

#include "spot/scenario/fields.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace spot::scenario {

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string SuggestClosest(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  int best_d = std::numeric_limits<int>::max();
  for (const std::string& c : candidates) {
    const int d = EditDistance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const int limit = std::max(2, static_cast<int>(key.size()) / 3);
  return best_d <= limit ? best : std::string();
}

const char* to_string(VelocityModel m) {
  switch (m) {
    case VelocityModel::kSpeedHeading: return "speed_heading";
    case VelocityModel::kPerAxis: return "per_axis";
    case VelocityModel::kStatic: return "static";
  }
  return "?";
}

const char* to_string(SensorKind k) { return k == SensorKind::kLidar ? "lidar" : "depth"; }

const char* to_string(LatencyModel m) { return m == LatencyModel::kFixed ? "fixed" : "measured"; }

namespace {

// A name that names files and is written bare in trials.csv (a scenario, a method): letters,
// digits and the characters of `extra`, and not dots alone. A comma, a quote or a slash would
// corrupt the row or the trace path; a scenario named ".." would write its output folder's parent.
bool IsPlainName(const std::string& s, const char* extra) {
  const bool allowed = std::all_of(s.begin(), s.end(), [extra](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || (c != '\0' && std::strchr(extra, c) != nullptr);
  });
  return allowed && s.find_first_not_of('.') != std::string::npos;
}

constexpr const char* kMethodNameRule =
    "use letters, digits, '-', '_' and '.' only, not dots alone (the name is a trials.csv field and names "
    "trace files)";

// The absolute folder of a file (a process method's programs resolve there).
std::string FolderOf(const std::string& file) {
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::absolute(std::filesystem::path(file), ec).parent_path();
  return ec ? std::string(".") : dir.string();
}

// The keys each section accepts: the field table (fields.hpp), one table for the walker and for
// sweep keys.
const std::vector<std::string>& KnownKeys(const std::string& section) {
  static const std::map<std::string, std::vector<std::string>> kKeys = [] {
    std::map<std::string, std::vector<std::string>> m;
    for (const char* s : {"", "arena", "obstacles", "vehicle", "sensor", "tracker", "planning", "campaign"}) m[s] = SectionKeys(s);
    return m;
  }();
  static const std::vector<std::string> kNone;
  const auto it = kKeys.find(section);
  return it == kKeys.end() ? kNone : it->second;
}

// Every key a sweep may set: `section.field` of the sections above and the top-level values;
// not the name (it seeds the worlds), not the campaign, not obstacles.counts (a campaign
// dimension already).
std::vector<std::string> SweepableKeys() {
  std::vector<std::string> out = {"start", "goal", "goal_tolerance_m", "time_limit_s", "ground_z_m"};
  for (const char* section : {"arena", "obstacles", "vehicle", "sensor", "tracker", "planning"})
    for (const std::string& k : KnownKeys(section))
      if (!(std::string(section) == "obstacles" && k == "counts")) out.push_back(std::string(section) + "." + k);
  return out;
}

// Compact text of a value node (scalars as written, lists as [a,b]).
std::string CompactText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    std::string s = "[";
    for (std::size_t i = 0; i < n.size(); ++i) s += (i ? "," : "") + CompactText(n[i]);
    return s + "]";
  }
  if (n.IsMap()) {
    std::string s = "{";
    bool first = true;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node k = it->first, v = it->second;
      s += (first ? "" : ",") + CompactText(k) + ":" + CompactText(v);
      first = false;
    }
    return s + "}";
  }
  return "null";
}

// Walks one document, collecting diagnostics.
class Reader {
 public:
  Reader(std::string file, std::vector<Diagnostic>* errors) : file_(std::move(file)), errors_(errors) {}

  SourceMark MarkOf(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.line < 0) return SourceMark{file_, 1, 1};
    return SourceMark{file_, m.line + 1, m.column + 1};
  }

  void Error(const SourceMark& mark, const std::string& path, const std::string& message) {
    errors_->push_back(Diagnostic{mark, path, message, Severity::kError});
  }
  void Error(const YAML::Node& n, const std::string& path, const std::string& message) {
    Error(MarkOf(n), path, message);
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  // Checks that n is a map whose keys are all known and unique. Returns false when n is not a map.
  bool CheckMap(const YAML::Node& n, const std::string& path, const std::vector<std::string>& known) {
    if (!n.IsMap()) {
      Error(n, path.empty() ? "(document)" : path, "expected a mapping of keys to values, got " + KindName(n));
      return false;
    }
    std::map<std::string, SourceMark> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const YAML::Node key = it->first;  // a copy: it-> returns a temporary proxy
      if (!key.IsScalar()) {
        Error(key, path.empty() ? "(document)" : path, "keys must be plain names");
        continue;
      }
      const std::string k = key.Scalar();
      const SourceMark km = MarkOf(key);
      auto [pos, inserted] = seen.emplace(k, km);
      if (!inserted) {
        Error(km, Join(path, k),
              "duplicate key (first given at line " + std::to_string(pos->second.line) + ")");
        continue;
      }
      if (std::find(known.begin(), known.end(), k) == known.end()) {
        std::string msg = "unknown key '" + k + "'";
        const std::string s = SuggestClosest(k, known);
        if (!s.empty()) msg += "; did you mean '" + s + "'?";
        Error(km, Join(path, k), msg);
      }
    }
    return true;
  }

  static std::string KindName(const YAML::Node& n) {
    if (n.IsNull()) return "nothing (null)";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    return "an undefined value";
  }

  // A double scalar (quoted strings are not numbers).
  bool Number(const YAML::Node& n, const std::string& path, double* out) {
    if (!n.IsScalar() || n.Tag() == "!") {
      Error(n, path, "expected a number, got " + (n.IsScalar() ? "the string " : std::string()) + KindName(n));
      return false;
    }
    const std::string& s = n.Scalar();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
      Error(n, path, "expected a finite number, got " + KindName(n));
      return false;
    }
    *out = v;
    return true;
  }

  bool Integer(const YAML::Node& n, const std::string& path, long long* out) {
    if (!n.IsScalar() || n.Tag() == "!") {
      Error(n, path, "expected an integer, got " + (n.IsScalar() ? "the string " : std::string()) + KindName(n));
      return false;
    }
    const std::string& s = n.Scalar();
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
      Error(n, path, "expected an integer, got " + KindName(n));
      return false;
    }
    *out = v;
    return true;
  }

  // An int within [lo, hi].
  void Int(const YAML::Node& parent, const char* key, const std::string& path, int* out, long long lo,
           long long hi = std::numeric_limits<int>::max()) {
    const YAML::Node n = parent[key];
    if (!n) return;
    long long v = 0;
    const std::string p = Join(path, key);
    if (!Integer(n, p, &v)) return;
    if (v < lo || v > hi) {
      Error(n, p, RangeMessage(static_cast<double>(v), static_cast<double>(lo), static_cast<double>(hi)));
      return;
    }
    *out = static_cast<int>(v);
  }

  static std::string Fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  // The bound as it is: "> 0" / ">= 0" without an upper end, "(0, 1e+09]" / "[0, 1e+09]" with one.
  static std::string RangeMessage(double v, double lo, double hi, bool open_lo = false) {
    std::string m = "value " + Fmt(v) + " out of range: must be ";
    if (hi == std::numeric_limits<int>::max() || std::isinf(hi)) return m + (open_lo ? "> " : ">= ") + Fmt(lo);
    return m + "in " + (open_lo ? "(" : "[") + Fmt(lo) + ", " + Fmt(hi) + "]";
  }

  // A double within [lo, hi] (strictly above lo when open_lo).
  void Real(const YAML::Node& parent, const char* key, const std::string& path, double* out, double lo,
            double hi = std::numeric_limits<double>::infinity(), bool open_lo = false) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string p = Join(path, key);
    double v = 0;
    if (!Number(n, p, &v)) return;
    if (v < lo || v > hi || (open_lo && v == lo)) {
      Error(n, p, RangeMessage(v, lo, hi, open_lo));
      return;
    }
    *out = v;
  }

  void Bool(const YAML::Node& parent, const char* key, const std::string& path, bool* out) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string p = Join(path, key);
    if (n.IsScalar() && n.Tag() != "!") {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "yes") { *out = true; return; }
      if (s == "false" || s == "False" || s == "no") { *out = false; return; }
    }
    Error(n, p, "expected true or false, got " + KindName(n));
  }

  // A value from a fixed set of names.
  template <typename E>
  void Enum(const YAML::Node& parent, const char* key, const std::string& path, E* out,
            const std::vector<std::pair<std::string, E>>& names) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string p = Join(path, key);
    std::vector<std::string> options;
    for (const auto& kv : names) options.push_back(kv.first);
    if (n.IsScalar()) {
      for (const auto& kv : names) {
        if (kv.first == n.Scalar()) {
          *out = kv.second;
          return;
        }
      }
    }
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "" : "|") + o;
    std::string msg = "expected one of " + list + ", got " + KindName(n);
    if (n.IsScalar()) {
      const std::string s = SuggestClosest(n.Scalar(), options);
      if (!s.empty()) msg += "; did you mean '" + s + "'?";
    }
    Error(n, p, msg);
  }

  // [lo, hi] with lo <= hi; lo >= min_lo.
  void Range(const YAML::Node& parent, const char* key, const std::string& path, UniformRange* out,
             double min_lo, bool open_min = false) {
    const YAML::Node n = parent[key];
    if (!n) return;
    const std::string p = Join(path, key);
    if (!n.IsSequence() || n.size() != 2) {
      Error(n, p, "expected a range [lo, hi], got " + KindName(n));
      return;
    }
    double lo = 0, hi = 0;
    const bool ok_lo = Number(n[0], p + "[0]", &lo);
    const bool ok_hi = Number(n[1], p + "[1]", &hi);
    if (!ok_lo || !ok_hi) return;
    if (lo > hi) {
      Error(n, p, "lo " + Fmt(lo) + " > hi " + Fmt(hi));
      return;
    }
    if (lo < min_lo || (open_min && lo == min_lo)) {
      Error(n[0], p + "[0]", "value " + Fmt(lo) + " out of range: must be " + (open_min ? "> " : ">= ") + Fmt(min_lo));
      return;
    }
    *out = UniformRange{lo, hi};
  }

  bool Vector3(const YAML::Node& n, const std::string& p, Vec3* out) {
    if (!n.IsSequence() || n.size() != 3) {
      Error(n, p, "expected a point [x, y, z], got " + KindName(n));
      return false;
    }
    Vec3 v;
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = Number(n[i], p + "[" + std::to_string(i) + "]", &v[i]) && ok;
    if (ok) *out = v;
    return ok;
  }

  // The top-level `name` (required; it names files).
  void ParseName(const YAML::Node& root, ScenarioSpec* spec) {
    const YAML::Node n = root["name"];
    if (!n) {
      Error(MarkOf(root), "name", "missing required key 'name'");
      return;
    }
    if (!n.IsScalar() || n.Scalar().empty()) {
      Error(n, "name", "expected a non-empty name, got " + KindName(n));
      return;
    }
    const std::string& s = n.Scalar();
    if (!IsPlainName(s, "-_.")) Error(n, "name", "use letters, digits, '-', '_' and '.' only, not dots alone (it names files)");
    else spec->name = s;
  }

  // `arena` (optional: the default box). True when the arena in *spec is valid; *arena_mark is
  // where start/goal problems are reported when they are defaulted.
  bool ParseArena(const YAML::Node& root, ScenarioSpec* spec, SourceMark* arena_mark) {
    *arena_mark = MarkOf(root);
    const YAML::Node a = root["arena"];
    if (!a) return true;
    *arena_mark = MarkOf(a);
    if (!CheckMap(a, "arena", KnownKeys("arena"))) return false;
    bool arena_ok = true;
    Vec3 lo = spec->arena.lo, hi = spec->arena.hi;
    if (a["lo"]) arena_ok = Vector3(a["lo"], "arena.lo", &lo) && arena_ok;
    if (a["hi"]) arena_ok = Vector3(a["hi"], "arena.hi", &hi) && arena_ok;
    if (arena_ok) {
      for (int i = 0; i < 3; ++i) {
        if (!(lo[i] < hi[i])) {
          Error(a, "arena", std::string("lo ") + Fmt(lo[i]) + " >= hi " + Fmt(hi[i]) + " on axis " + "xyz"[i]);
          arena_ok = false;
        }
      }
    }
    if (arena_ok) spec->arena = Aabb{lo, hi};
    return arena_ok;
  }

  void Parse(const YAML::Node& root, ScenarioSpec* spec) {
    if (!CheckMap(root, "", KnownKeys(""))) return;
    ParseName(root, spec);
    SourceMark arena_mark;
    const bool arena_ok = ParseArena(root, spec, &arena_mark);
    Real(root, "goal_tolerance_m", "", &spec->goal_tolerance_m, 0.0, 1e9, true);
    Real(root, "time_limit_s", "", &spec->time_limit_s, 0.0, 1e9, true);
    Real(root, "ground_z_m", "", &spec->ground_z_m, -1e9);
    for (const char* key : {"start", "goal"}) {
      const YAML::Node n = root[key];
      Vec3* target = std::string(key) == "start" ? &spec->start : &spec->goal;
      if (n && !Vector3(n, key, target)) continue;
      if (!arena_ok) continue;
      const Vec3& p = *target;
      const bool inside = p.x() >= spec->arena.lo.x() && p.x() <= spec->arena.hi.x() &&
                          p.y() >= spec->arena.lo.y() && p.y() <= spec->arena.hi.y() &&
                          p.z() > spec->ground_z_m && p.z() < spec->arena.hi.z();
      if (!inside) {
        Error(n ? MarkOf(n) : arena_mark, key,
              "point (" + Fmt(p.x()) + ", " + Fmt(p.y()) + ", " + Fmt(p.z()) +
                  ") is outside the arena (x-y box, above ground_z_m, below arena.hi z)");
      }
    }
    if (const YAML::Node n = root["obstacles"]) ParseObstacles(n, spec);
    if (const YAML::Node n = root["vehicle"]) ParseVehicle(n, spec);
    if (const YAML::Node n = root["sensor"]) ParseSensor(n, spec);
    if (const YAML::Node n = root["tracker"]) ParseTracker(n, spec);
    if (const YAML::Node n = root["planning"]) ParsePlanning(n, spec);
    if (const YAML::Node n = root["campaign"]) {
      ParseCampaign(n, &spec->campaign);
    }
    if (spec->campaign.methods.empty() && !root["campaign"]) {
      spec->campaign.methods_default = true;
      spec->campaign.methods_mark = MarkOf(root);
    }
  }

  // The section's fields in table order (fields.hpp): numbers, integers and bools are read and
  // range-checked from the table; every other field is handed to `other` (enums, ranges, lists).
  void Fields(const YAML::Node& n, const std::string& section, ScenarioSpec* spec,
              const std::function<void(const std::string& key)>& other) {
    for (const FieldInfo& f : ScenarioFields()) {
      if (f.section != section) continue;
      const FieldRef ref = f.ref ? f.ref(*spec) : FieldRef{};
      if (double* const* d = std::get_if<double*>(&ref)) {
        Real(n, f.key.c_str(), section, *d, f.lo, f.hi, f.open_lo);
      } else if (int* const* i = std::get_if<int*>(&ref)) {
        Int(n, f.key.c_str(), section, *i, static_cast<long long>(f.lo), static_cast<long long>(f.hi));
      } else if (bool* const* b = std::get_if<bool*>(&ref)) {
        Bool(n, f.key.c_str(), section, *b);
      } else if (other) {
        other(f.key);
      }
    }
  }

  void ParseObstacles(const YAML::Node& n, ScenarioSpec* spec) {
    const std::string p = "obstacles";
    ObstacleSpec& o = spec->obstacles;
    o.mark = MarkOf(n);
    if (!CheckMap(n, p, KnownKeys(p))) return;
    if (const YAML::Node c = n["counts"]) {
      if (!c.IsSequence() || c.size() == 0) {
        Error(c, p + ".counts", "expected a non-empty list of obstacle counts, got " + KindName(c));
      } else {
        std::vector<int> counts;
        std::set<long long> seen;
        for (std::size_t i = 0; i < c.size(); ++i) {
          const std::string ip = p + ".counts[" + std::to_string(i) + "]";
          long long v = 0;
          if (!Integer(c[i], ip, &v)) continue;
          if (v < 0 || v > 100000) {
            Error(c[i], ip, RangeMessage(static_cast<double>(v), 0, 100000));
            continue;
          }
          if (!seen.insert(v).second) {
            Error(c[i], ip, "count " + std::to_string(v) + " is listed twice");
            continue;
          }
          counts.push_back(static_cast<int>(v));
        }
        o.counts = counts;
      }
    }
    Fields(n, p, spec, [&](const std::string& key) {
      if (key == "diameter_m") Range(n, "diameter_m", p, &o.diameter_m, 0.0, true);
      if (key == "velocity_model")
        Enum<VelocityModel>(n, "velocity_model", p, &o.velocity_model,
                            {{"speed_heading", VelocityModel::kSpeedHeading},
                             {"per_axis", VelocityModel::kPerAxis},
                             {"static", VelocityModel::kStatic}});
      if (key == "speed_mps") Range(n, "speed_mps", p, &o.speed_mps, 0.0);
      if (key == "axis_velocity_mps") Range(n, "axis_velocity_mps", p, &o.axis_velocity_mps, -1e9);
    });
  }

  void ParseVehicle(const YAML::Node& n, ScenarioSpec* spec) {
    const std::string p = "vehicle";
    VehicleSpec* v = &spec->vehicle;
    if (!CheckMap(n, p, KnownKeys(p))) return;
    Fields(n, p, spec, nullptr);
    physics_hz_ = v->physics_hz;
    if (const YAML::Node c = n["control_hz"]; c && !Divides(v->control_hz, v->physics_hz)) {
      Error(c, p + ".control_hz",
            "control rate " + Fmt(v->control_hz) + " Hz does not divide the physics rate " +
                Fmt(v->physics_hz) + " Hz");
    } else if (const YAML::Node ph = n["physics_hz"]; ph && !Divides(v->control_hz, v->physics_hz)) {
      Error(ph, p + ".physics_hz",
            "physics rate " + Fmt(v->physics_hz) + " Hz is not a multiple of the control rate " +
                Fmt(v->control_hz) + " Hz");
    }
  }

  // True when hi / lo is a positive integer (to 1e-9).
  static bool Divides(double lo, double hi) {
    if (lo <= 0 || hi <= 0) return true;  // reported as a range error already
    const double r = hi / lo;
    return r >= 1.0 - 1e-9 && std::fabs(r - std::round(r)) < 1e-9;
  }

  void ParseSensor(const YAML::Node& n, ScenarioSpec* spec) {
    const std::string p = "sensor";
    SensorSpec& s = spec->sensor;
    if (!CheckMap(n, p, KnownKeys(p))) return;
    Fields(n, p, spec, [&](const std::string& key) {
      if (key == "kind") Enum<SensorKind>(n, "kind", p, &s.kind, {{"lidar", SensorKind::kLidar}, {"depth", SensorKind::kDepth}});
    });
    if (const YAML::Node r = n["rate_hz"]; r && !Divides(s.rate_hz, physics_hz_)) {
      Error(r, p + ".rate_hz",
            "sensor rate " + Fmt(s.rate_hz) + " Hz does not divide the physics rate " + Fmt(physics_hz_) + " Hz");
    }
  }

  void ParseTracker(const YAML::Node& n, ScenarioSpec* spec) {
    const std::string p = "tracker";
    if (!CheckMap(n, p, KnownKeys(p))) return;
    Fields(n, p, spec, nullptr);
  }

  void ParsePlanning(const YAML::Node& n, ScenarioSpec* spec) {
    const std::string p = "planning";
    PlanningSpec* pl = &spec->planning;
    if (!CheckMap(n, p, KnownKeys(p))) return;
    Fields(n, p, spec, [&](const std::string& key) {
      if (key == "latency_model")
        Enum<LatencyModel>(n, "latency_model", p, &pl->latency_model,
                           {{"fixed", LatencyModel::kFixed}, {"measured", LatencyModel::kMeasured}});
    });
    if (!(pl->z_min_m < pl->z_max_m)) {
      const YAML::Node at = n["z_max_m"] ? n["z_max_m"] : n;
      Error(at, p, "z_min_m " + Fmt(pl->z_min_m) + " must be below z_max_m " + Fmt(pl->z_max_m));
    }
  }

  // campaign.plugins: a list of paths (relative ones against the file's folder).
  void ParsePlugins(const YAML::Node& n, const std::string& p, CampaignSpec* c) {
    if (!n.IsSequence()) {
      Error(n, p, "expected a list of plugin paths, got " + KindName(n));
      return;
    }
    const std::size_t slash = file_.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : file_.substr(0, slash + 1);
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node e = n[i];
      if (!e.IsScalar() || e.Tag() == "!" || e.Scalar().empty()) {
        Error(e, p + "[" + std::to_string(i) + "]", "expected a plugin path (a non-empty string), got " + KindName(e));
        continue;
      }
      const std::string& path = e.Scalar();
      c->plugins.push_back(path.front() == '/' ? path : dir + path);
      c->plugin_marks.push_back(MarkOf(e));
    }
  }

  void ParseCampaign(const YAML::Node& n, CampaignSpec* c) {
    const std::string p = "campaign";
    c->mark = MarkOf(n);
    if (!CheckMap(n, p, KnownKeys(p))) return;
    if (!cell_mode_) {
      if (const YAML::Node sw = n["sweep"]) { sweep_.reset(sw); has_sweep_ = true; }
      if (const YAML::Node cl = n["cells"]) { cells_.reset(cl); has_cells_ = true; }
    }
    if (const YAML::Node m = n["methods"]) {
      if (!m.IsSequence() || m.size() == 0) {
        Error(m, p + ".methods", "expected a non-empty list of methods, got " + KindName(m) +
                                     (m.IsSequence() ? " (empty)" : ""));
      } else {
        std::map<std::string, int> seen_line;
        for (std::size_t i = 0; i < m.size(); ++i) {
          MethodSpec ms;
          const std::string ip = p + ".methods[" + std::to_string(i) + "]";
          if (!ParseMethod(m[i], ip, &ms)) continue;
          auto [it, inserted] = seen_line.emplace(ms.name, ms.mark.line);
          if (!inserted) {
            Error(ms.mark, ip, "method '" + ms.name + "' listed twice (first at line " +
                                   std::to_string(it->second) + ")");
            continue;
          }
          c->methods.push_back(std::move(ms));
        }
      }
    } else {
      c->methods_default = true;
      c->methods_mark = MarkOf(n);
    }
    if (const YAML::Node pl = n["plugins"]) ParsePlugins(pl, p + ".plugins", c);
    Int(n, "trials", p, &c->trials, 1, 1000000);
    if (const YAML::Node s = n["seed"]) {
      bool ok = s.IsScalar() && s.Tag() != "!" && !s.Scalar().empty();
      std::uint64_t v = 0;
      if (ok) {
        const std::string& t = s.Scalar();
        ok = std::all_of(t.begin(), t.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
        if (ok) {
          errno = 0;
          char* end = nullptr;
          v = std::strtoull(t.c_str(), &end, 10);
          ok = errno != ERANGE && end == t.c_str() + t.size();
        }
      }
      if (ok) c->seed = v;
      else Error(s, p + ".seed", "expected an unsigned 64-bit integer, got " + KindName(s));
    }
  }

  // A scalar as a method option value, typed as everywhere (TypeOptionScalar), with its mark.
  OptionValue TypedOptionValue(const YAML::Node& v) const {
    OptionValue ov = TypeOptionScalar(v.Scalar(), v.Tag() == "!");
    ov.mark = MarkOf(v);
    return ov;
  }

  // A method entry's `options:` mapping into ms->options (each value typed; duplicate keys refused).
  bool ParseMethodOptions(const YAML::Node& o, const std::string& p, MethodSpec* ms) {
    if (!o.IsMap()) {
      Error(o, p + ".options", "expected a mapping of option names to values, got " + KindName(o));
      return false;
    }
    bool ok = true;
    std::set<std::string> seen;
    for (auto it = o.begin(); it != o.end(); ++it) {
      const YAML::Node k = it->first;  // copies: it-> returns a temporary proxy
      const YAML::Node v = it->second;
      const std::string kp = p + ".options." + (k.IsScalar() ? k.Scalar() : "?");
      if (!k.IsScalar()) { Error(k, p + ".options", "keys must be plain names"); ok = false; continue; }
      if (!seen.insert(k.Scalar()).second) { Error(k, kp, "duplicate key"); ok = false; continue; }
      if (!v.IsScalar()) { Error(v, kp, "expected a number, true/false or a string, got " + KindName(v)); ok = false; continue; }
      ms->options[k.Scalar()] = TypedOptionValue(v);
    }
    return ok;
  }

  // A process-planner method (docs/process-protocol.md): {name, command: [...], caps: {speed_mps,
  // accel_mps2}, label, options}. Read as written: the command, the folder it runs in (this file's),
  // the caps and the options typed as any method's; bench/process makes it a method
  // (process::MakeProcessVariant) and its descriptor checks the values.
  bool ParseProcessMethod(const YAML::Node& n, const std::string& p, MethodSpec* ms) {
    const YAML::Node name = n["name"];
    if (!name || !name.IsScalar() || name.Scalar().empty()) {
      Error(name ? name : n, p + ".name", "a process method needs a name");
      return false;
    }
    ms->name = name.Scalar();
    ms->mark = MarkOf(name);
    if (!IsPlainName(ms->name, "-_.")) {
      Error(name, p + ".name", kMethodNameRule);
      return false;
    }
    bool ok = true;
    if (n["base"]) {
      Error(n["base"], p + ".base", "a process method (with `command`) has no base");
      ok = false;
    }
    const YAML::Node c = n["command"];
    ms->command_mark = MarkOf(c);
    ms->command_dir = FolderOf(file_);
    if (!c.IsSequence() || c.size() == 0) {
      Error(c, p + ".command", "expected a list of strings (the program and its arguments), got " + KindName(c));
      ok = false;
    } else {
      for (std::size_t i = 0; i < c.size(); ++i) {
        if (!c[i].IsScalar() || c[i].Scalar().empty()) {
          Error(c[i], p + ".command[" + std::to_string(i) + "]", "expected a non-empty string, got " + KindName(c[i]));
          ok = false;
          continue;
        }
        ms->command.push_back(c[i].Scalar());
      }
    }
    if (const YAML::Node l = n["label"]) {
      if (!l.IsScalar() || l.Scalar().empty()) {
        Error(l, p + ".label", "expected a non-empty label, got " + KindName(l));
        ok = false;
      } else {
        ms->label = l.Scalar();
      }
    }
    const YAML::Node caps = n["caps"];
    if (!caps) {
      Error(n, p, "a process method declares its caps: caps: {speed_mps: ..., accel_mps2: ...}");
      ok = false;
    } else if (!caps.IsMap()) {
      Error(caps, p + ".caps", "expected {speed_mps: ..., accel_mps2: ...}, got " + KindName(caps));
      ok = false;
    } else if (!CheckMap(caps, p + ".caps", {"speed_mps", "accel_mps2"})) {
      ok = false;
    } else {
      for (const char* k : {"speed_mps", "accel_mps2"}) {
        const YAML::Node v = caps[k];
        OptionValue ov;
        if (!v || !v.IsScalar() || !std::holds_alternative<double>((ov = TypedOptionValue(v)).value)) {
          Error(v ? v : caps, p + ".caps." + k, "expected a number (the cap is hard, as for every method)");
          ok = false;
          continue;
        }
        ms->caps[k] = ov;  // the range is checked by the descriptor
      }
    }
    if (const YAML::Node o = n["options"]) ok = ParseMethodOptions(o, p, ms) && ok;
    return ok;
  }

  bool ParseMethod(const YAML::Node& n, const std::string& p, MethodSpec* ms) {
    ms->mark = MarkOf(n);
    if (n.IsScalar() && n.Tag() != "!" ) {
      if (n.Scalar().empty()) { Error(n, p, "empty method name"); return false; }
      ms->name = n.Scalar();
      return true;
    }
    if (n.IsScalar()) { ms->name = n.Scalar(); return !ms->name.empty(); }
    if (!n.IsMap()) {
      Error(n, p, "expected a method name or {name: ..., base: ..., label: ..., options: {...}}, got " + KindName(n));
      return false;
    }
    if (!CheckMap(n, p, {"name", "base", "label", "options", "command", "caps"})) return false;
    if (n["command"]) return ParseProcessMethod(n, p, ms);
    const YAML::Node name = n["name"];
    if (!name) {
      Error(n, p, "missing required key 'name'");
      return false;
    }
    if (!name.IsScalar() || name.Scalar().empty()) {
      Error(name, p + ".name", "expected a method name, got " + KindName(name));
      return false;
    }
    ms->name = name.Scalar();
    ms->mark = MarkOf(name);
    if (!IsPlainName(ms->name, "-_.")) {
      Error(name, p + ".name", kMethodNameRule);
      return false;
    }
    bool ok = true;
    // A variant: `base` names the registered method it runs (checked by the registry in bench/).
    if (const YAML::Node b = n["base"]) {
      if (!b.IsScalar() || b.Scalar().empty()) {
        Error(b, p + ".base", "expected a registered method name, got " + KindName(b));
        ok = false;
      } else {
        ms->base = b.Scalar();
        ms->base_mark = MarkOf(b);
      }
    }
    if (const YAML::Node l = n["label"]) {
      if (!l.IsScalar() || l.Scalar().empty()) {
        Error(l, p + ".label", "expected a non-empty label, got " + KindName(l));
        ok = false;
      } else if (!ms->base.empty()) {
        ms->label = l.Scalar();
      } else {
        Error(l, p + ".label", "only a variant (with `base`) takes a label; the registered method has its own");
        ok = false;
      }
    }
    if (const YAML::Node o = n["options"]) ok = ParseMethodOptions(o, p, ms) && ok;
    return ok;
  }

  // Parse as one cell of a sweep: campaign.sweep and campaign.cells are not read again.
  void set_cell_mode() { cell_mode_ = true; }

  // One setting of a cell before it is applied: the key path and where its value sits in the
  // document (campaign.sweep.KEY[index] or campaign.cells[index].set.KEY).
  struct PendingSetting {
    std::string key;
    bool from_sweep = true;
    std::size_t index = 0;
    std::string value_text;
    SourceMark mark;
  };
  struct PendingCell {
    std::string name;
    std::vector<PendingSetting> settings;
  };

  // A sweep key: a field the scenario has (SweepableKeys), written as section.field.
  bool CheckSweepKey(const YAML::Node& key, const std::string& path) {
    if (!key.IsScalar() || key.Scalar().empty()) {
      Error(key, path, "expected a scenario field such as planning.latency_s, got " + KindName(key));
      return false;
    }
    const std::string k = key.Scalar();
    const std::vector<std::string> keys = SweepableKeys();
    if (std::find(keys.begin(), keys.end(), k) != keys.end()) return true;
    std::string msg;
    if (k == "name") msg = "the scenario name cannot be swept (it seeds the worlds)";
    else if (k.rfind("campaign", 0) == 0) msg = "the campaign cannot be swept (methods, trials and seed are the same in every cell)";
    else if (k == "obstacles.counts") msg = "obstacle counts are a campaign dimension already: list them in obstacles.counts";
    else {
      msg = "'" + k + "' is not a scenario field (write section.field, e.g. planning.latency_s)";
      const std::string sug = SuggestClosest(k, keys);
      if (!sug.empty()) msg += "; did you mean '" + sug + "'?";
    }
    Error(key, Join(path, k), msg);
    return false;
  }

  // Reads campaign.sweep / campaign.cells (noted by ParseCampaign) into cell definitions.
  std::vector<PendingCell> ReadCellDefinitions() {
    if (has_sweep_ && has_cells_) {
      Error(cells_, "campaign.cells", "give either campaign.sweep (a cartesian product) or campaign.cells (named cells), not both");
      return {};
    }
    if (has_sweep_) return ReadSweep();
    if (has_cells_) return ReadCells();
    return {};
  }

  // One axis of campaign.sweep: a scenario field and its list of values.
  using SweepAxis = std::pair<std::string, YAML::Node>;

  // campaign.sweep: the cartesian product of its axes (empty after any problem).
  std::vector<PendingCell> ReadSweep() {
    const std::string p = "campaign.sweep";
    if (!sweep_.IsMap() || sweep_.size() == 0) {
      Error(sweep_, p, "expected a mapping of scenario fields to lists of values, got " + KindName(sweep_));
      return {};
    }
    std::vector<SweepAxis> axes;
    if (!ReadSweepAxes(p, &axes) || axes.empty()) return {};
    return ExpandSweep(axes);
  }

  // Checks every key and value list of campaign.sweep (reporting each problem). True when all valid.
  bool ReadSweepAxes(const std::string& p, std::vector<SweepAxis>* axes) {
    std::set<std::string> seen;
    bool ok = true;
    for (auto it = sweep_.begin(); it != sweep_.end(); ++it) {
      const YAML::Node k = it->first, v = it->second;  // copies: it-> returns a temporary proxy
      if (!CheckSweepKey(k, p)) { ok = false; continue; }
      const std::string kp = Join(p, k.Scalar());
      if (!seen.insert(k.Scalar()).second) { Error(k, kp, "duplicate key"); ok = false; continue; }
      if (!v.IsSequence() || v.size() == 0) {
        Error(v, kp, "expected a non-empty list of values, got " + KindName(v) + (v.IsSequence() ? " (empty)" : ""));
        ok = false;
        continue;
      }
      // A value listed twice would make two cells of one name: two rows of one key.
      std::map<std::string, int> first_line;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const YAML::Node x = v[i];
        const std::string text = CompactText(x);
        const auto [at, inserted] = first_line.emplace(text, MarkOf(x).line);
        if (!inserted) {
          Error(x, kp + "[" + std::to_string(i) + "]",
                "value " + text + " is listed twice (first at line " + std::to_string(at->second) + ")");
          ok = false;
        }
      }
      axes->push_back({k.Scalar(), v});
    }
    // The product is refused before it is expanded.
    long double cells = 1;
    for (const SweepAxis& a : *axes) cells *= static_cast<long double>(a.second.size());
    if (ok && cells > static_cast<long double>(kMaxSweepCells)) {
      Error(sweep_, p, "the sweep has " + ReadableCount(cells) + " cells (the product of its list lengths); at most " +
                           std::to_string(kMaxSweepCells) + " are allowed (results/SCHEMA.md \"Limits\")");
      ok = false;
    }
    return ok;
  }

  static std::string ReadableCount(long double n) {
    std::ostringstream s;
    if (n < 1e15L) s << static_cast<long long>(n);
    else s << std::setprecision(3) << static_cast<double>(n);
    return s.str();
  }

  // Every combination of the axes' values, named "key=value key=value"; the last key varies fastest.
  std::vector<PendingCell> ExpandSweep(const std::vector<SweepAxis>& axes) const {
    std::vector<PendingCell> out;
    std::vector<std::size_t> at(axes.size(), 0);
    while (true) {
      PendingCell c;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const YAML::Node v = axes[a].second[at[a]];
        PendingSetting st{axes[a].first, true, at[a], CompactText(v), MarkOf(v)};
        c.name += (c.name.empty() ? "" : " ") + st.key + "=" + st.value_text;
        c.settings.push_back(st);
      }
      out.push_back(std::move(c));
      // Odometer: the last key varies fastest.
      std::size_t a = axes.size();
      bool carried_out = true;
      while (a > 0) {
        --a;
        if (++at[a] < axes[a].second.size()) { carried_out = false; break; }
        at[a] = 0;
      }
      if (carried_out) return out;
    }
  }

  // campaign.cells: the named cells in file order (empty after any problem).
  std::vector<PendingCell> ReadCells() {
    const std::string p = "campaign.cells";
    if (!cells_.IsSequence() || cells_.size() == 0) {
      Error(cells_, p, "expected a non-empty list of cells {name: ..., set: {field: value, ...}}, got " +
                           KindName(cells_) + (cells_.IsSequence() ? " (empty)" : ""));
      return {};
    }
    if (static_cast<long long>(cells_.size()) > kMaxSweepCells) {
      Error(cells_, p, "campaign.cells lists " + std::to_string(cells_.size()) + " cells; at most " +
                           std::to_string(kMaxSweepCells) + " are allowed (results/SCHEMA.md \"Limits\")");
      return {};
    }
    std::vector<PendingCell> out;
    std::map<std::string, int> names;  // cell name -> its line, for "listed twice"
    bool ok = true;
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      PendingCell pc;
      if (!ReadCell(i, &names, &pc)) { ok = false; continue; }
      out.push_back(std::move(pc));
    }
    if (!ok) return {};
    return out;
  }

  // campaign.cells[i]: its name (checked, unique) and its settings. False after any problem.
  bool ReadCell(std::size_t i, std::map<std::string, int>* names, PendingCell* pc) {
    const YAML::Node c = cells_[i];
    const std::string ip = "campaign.cells[" + std::to_string(i) + "]";
    if (!CheckMap(c, ip, {"name", "set"})) return false;
    const YAML::Node name = c["name"];
    if (!name) { Error(c, ip, "missing required key 'name'"); return false; }
    const std::string np = ip + ".name";
    if (!name.IsScalar() || name.Scalar().empty()) { Error(name, np, "expected a non-empty name, got " + KindName(name)); return false; }
    pc->name = name.Scalar();
    if (!IsPlainName(pc->name, "-_.=")) { Error(name, np, "use letters, digits, '-', '_', '.' and '=' only, not dots alone (it names trace folders)"); return false; }
    auto [pos, inserted] = names->emplace(pc->name, MarkOf(name).line);
    if (!inserted) { Error(name, np, "cell '" + pc->name + "' listed twice (first at line " + std::to_string(pos->second) + ")"); return false; }
    const YAML::Node set = c["set"];
    if (!set) return true;
    return ReadCellSettings(set, ip + ".set", i, pc);
  }

  // A cell's `set:` mapping (null: no settings). False after any problem.
  bool ReadCellSettings(const YAML::Node& set, const std::string& sp, std::size_t i, PendingCell* pc) {
    if (!set.IsMap() && !set.IsNull()) { Error(set, sp, "expected a mapping of scenario fields to values, got " + KindName(set)); return false; }
    if (!set.IsMap()) return true;
    std::set<std::string> seen;
    bool ok = true;
    for (auto it = set.begin(); it != set.end(); ++it) {
      const YAML::Node k = it->first, v = it->second;  // copies
      if (!CheckSweepKey(k, sp)) { ok = false; continue; }
      if (!seen.insert(k.Scalar()).second) { Error(k, Join(sp, k.Scalar()), "duplicate key"); ok = false; continue; }
      pc->settings.push_back(PendingSetting{k.Scalar(), false, i, CompactText(v), MarkOf(v)});
    }
    return ok;
  }

  // campaign.sweep and campaign.cells of the document (undefined when absent).
  YAML::Node sweep_, cells_;
  bool has_sweep_ = false, has_cells_ = false;

 private:
  std::string file_;
  std::vector<Diagnostic>* errors_;
  double physics_hz_ = VehicleSpec{}.physics_hz;
  bool cell_mode_ = false;
};

// Sets `key` (section.field or a top-level field) of `root` to `value` (the node itself, so that
// its marks stay the ones of the file).
void SetPath(YAML::Node root, const std::string& key, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = cur[parts[i]];
    cur.reset(next);  // rebind (operator= would overwrite the node cur refers to)
  }
  cur[parts.back()] = value;
}

// The nodes of a document (aliases counted at every use).
long long CountNodes(const YAML::Node& n) {
  long long count = 1;
  if (n.IsMap())
    for (auto it = n.begin(); it != n.end(); ++it) count += CountNodes(it->first) + CountNodes(it->second);
  else if (n.IsSequence())
    for (auto it = n.begin(); it != n.end(); ++it) count += CountNodes(*it);
  return count;
}

// Walks the document as the reader will, aliases expanded, and stops at the first node beyond
// the budget (kYamlNodeSlack + the file's bytes) or deeper than kYamlMaxDepth: what the reader
// then does is bounded by the file's size. False with the diagnostic at that node.
class ExpansionBudget {
 public:
  ExpansionBudget(const std::string& file, long long budget) : file_(file), left_(budget), budget_(budget) {}
  bool Walk(const YAML::Node& n, int depth, std::vector<Diagnostic>* errors) {
    if (--left_ < 0 || depth > kYamlMaxDepth) {
      const YAML::Mark m = n.Mark();
      errors->push_back(Diagnostic{
          SourceMark{file_, std::max(m.line, 0) + 1, std::max(m.column, 0) + 1}, "",
          left_ < 0 ? "the document expands (through aliases) to more than " + std::to_string(budget_) +
                          " nodes, more than a file of its size can hold (results/SCHEMA.md \"Limits\")"
                    : "nested more than " + std::to_string(kYamlMaxDepth) + " levels deep"});
      return false;
    }
    if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it)
        if (!Walk(it->first, depth + 1, errors) || !Walk(it->second, depth + 1, errors)) return false;
    } else if (n.IsSequence()) {
      for (auto it = n.begin(); it != n.end(); ++it)
        if (!Walk(*it, depth + 1, errors)) return false;
    }
    return true;
  }

 private:
  std::string file_;
  long long left_, budget_;
};

bool CheckExpansion(const YAML::Node& root, const std::string& file, std::size_t bytes, std::vector<Diagnostic>* errors) {
  ExpansionBudget budget(file, kYamlNodeSlack + static_cast<long long>(bytes));
  return budget.Walk(root, 0, errors);
}

// Every cell's scenario: the document parsed again with the cell's values set; an error that the
// file alone does not have belongs to the cell (the message names it) and carries the mark of
// the value that caused it.
void BuildCells(const YAML::Node& doc, const std::string& file_name, Reader* base, LoadResult* r) {
  const std::vector<Reader::PendingCell> defs = base->ReadCellDefinitions();
  if (defs.empty() || !r->errors.empty()) return;
  // One cell's document is the file without campaign.sweep / campaign.cells (a cell does not
  // read them) with the cell's values set: its size does not grow with the number of cells, so
  // building every cell is linear in their number (a copy of the whole file per cell was not).
  YAML::Node skeleton = YAML::Clone(doc);
  if (skeleton["campaign"] && skeleton["campaign"].IsMap()) {
    skeleton["campaign"].remove("sweep");
    skeleton["campaign"].remove("cells");
  }
  const long long nodes = CountNodes(skeleton);
  if (nodes * static_cast<long long>(defs.size()) > kMaxSweepWork) {
    const YAML::Node at = base->has_sweep_ ? base->sweep_ : base->cells_;
    const YAML::Mark m = at.Mark();
    r->errors.push_back(Diagnostic{SourceMark{file_name, m.line + 1, m.column + 1},
                                   base->has_sweep_ ? "campaign.sweep" : "campaign.cells",
                                   std::to_string(defs.size()) + " cells of a " + std::to_string(nodes) +
                                       "-node scenario are more than the reader builds (cells x nodes at most " +
                                       std::to_string(kMaxSweepWork) + ", results/SCHEMA.md \"Limits\")"});
    return;
  }
  std::set<std::string> known;
  std::vector<SweepCell> cells;
  const YAML::Node& sweep = base->sweep_;
  const YAML::Node& cell_list = base->cells_;
  for (const Reader::PendingCell& def : defs) {
    YAML::Node root = YAML::Clone(skeleton);
    for (const Reader::PendingSetting& st : def.settings) {
      YAML::Node value;
      if (st.from_sweep) value.reset(sweep[st.key][st.index]);
      else value.reset(cell_list[st.index]["set"][st.key]);
      // A copy of the value: assigning the file's own node would merge the file's node memory
      // into this cell's (yaml-cpp shares it from then on), so that it would grow with every
      // cell, quadratic in their number. Copies carry no marks: see below.
      SetPath(root, st.key, YAML::Clone(value));
    }
    std::vector<Diagnostic> cell_errors;
    Reader reader(file_name, &cell_errors);
    reader.set_cell_mode();
    auto spec = std::make_shared<ScenarioSpec>();
    spec->source_file = file_name;
    spec->campaign.methods.clear();
    reader.Parse(root, spec.get());
    for (Diagnostic d : cell_errors) {
      // The file alone is valid (checked above), so a cell's error is caused by its values: it
      // gets the mark of the setting it names (the first setting when it names none).
      const Reader::PendingSetting* cause = &def.settings.front();
      for (const Reader::PendingSetting& st : def.settings)
        if (d.key_path == st.key || d.key_path.rfind(st.key + ".", 0) == 0 || d.key_path.rfind(st.key + "[", 0) == 0)
          cause = &st;
      d.mark = cause->mark;
      d.message += " (in sweep cell '" + def.name + "')";
      if (known.insert(FormatDiagnostic(d)).second) r->errors.push_back(d);
    }
    SweepCell c;
    c.name = def.name;
    for (const Reader::PendingSetting& st : def.settings) c.settings.push_back(SweepSetting{st.key, st.value_text, st.mark});
    c.spec = std::move(spec);
    cells.push_back(std::move(c));
  }
  if (r->errors.empty()) r->spec.campaign.cells = std::move(cells);
}


}  // namespace

LoadResult ParseScenarioText(const std::string& text, const std::string& file_name) {
  LoadResult r;
  r.spec.source_file = file_name;
  r.spec.campaign.methods.clear();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 1;
    const int col = e.mark.column >= 0 ? e.mark.column + 1 : 1;
    r.errors.push_back(Diagnostic{SourceMark{file_name, line, col}, "", "YAML syntax: " + e.msg});
    return r;
  }
  Reader reader(file_name, &r.errors);
  try {
    if (!CheckExpansion(root, file_name, text.size(), &r.errors)) return r;
    reader.Parse(root, &r.spec);
    BuildCells(root, file_name, &reader, &r);
  } catch (const YAML::Exception& e) {
    // Defensive: the walker checks kinds before access, so this should not happen.
    r.errors.push_back(Diagnostic{SourceMark{file_name, e.mark.line + 1, e.mark.column + 1}, "", e.msg});
  }
  return r;
}

OptionValue TypeOptionScalar(const std::string& text, bool quoted) {
  OptionValue ov;
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (quoted) ov.value = text;
  else if (text == "true" || text == "false") ov.value = (text == "true");
  else if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(d)) ov.value = d;
  else ov.value = text;
  return ov;
}

LoadResult LoadScenarioFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    LoadResult r;
    r.errors.push_back(Diagnostic{SourceMark{path, 1, 1}, "", "cannot open file"});
    return r;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseScenarioText(ss.str(), path);
}

}  // namespace spot::scenario
