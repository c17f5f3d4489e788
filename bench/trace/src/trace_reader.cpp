#include "spot/trace/trace_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <simdjson.h>

namespace spot::trace {

WorldDef TraceHeader::world() const {
  WorldDef w;
  w.arena = arena;
  w.cylinders = cylinders;
  w.start = start;
  w.goal = goal;
  return w;
}

double Trace::t_end_s() const {
  double t = 0.0;
  if (!states.empty()) t = std::max(t, states.back().t_s);
  if (!tracked.empty()) t = std::max(t, tracked.back().t_s);
  if (!clouds.empty()) t = std::max(t, clouds.back().t_s);
  if (!modes.empty()) t = std::max(t, modes.back().t_s);
  if (!plans.empty()) t = std::max(t, plans.back().t_s);
  return t;
}

Diagnostic TraceError::diagnostic() const { return Diagnostic{SourceMark{source, line, column}, "", message}; }

std::string TraceError::to_string() const { return FormatDiagnostic(diagnostic()); }

namespace {

using simdjson::dom::element;
using simdjson::dom::element_type;

// A semantic error inside one line (a missing or mistyped field). Thrown only inside this file and
// caught by ParseTrace, which turns it into a TraceError: the public API never throws.
struct FieldError {
  std::string message;
};

[[noreturn]] void Fail(const std::string& msg) { throw FieldError{msg}; }

// Lower-case name of a JSON value's kind, for messages.
const char* KindName(const element& v) {
  switch (v.type()) {
    case element_type::ARRAY: return "array";
    case element_type::OBJECT: return "object";
    case element_type::INT64:
    case element_type::UINT64:
    case element_type::DOUBLE: return "number";
    case element_type::STRING: return "string";
    case element_type::BOOL: return "bool";
    case element_type::NULL_VALUE: return "null";
  }
  return "value";
}

// The member `key` of an object (the first one when a key repeats), or nullopt.
std::optional<element> Find(const element& obj, const char* key) {
  element v;
  if (obj.at_key(key).get(v) != simdjson::SUCCESS) return std::nullopt;
  return v;
}

// Find, with a JSON null treated as absent.
std::optional<element> FindNonNull(const element& obj, const char* key) {
  std::optional<element> v = Find(obj, key);
  if (v && v->is_null()) return std::nullopt;
  return v;
}

element Require(const element& obj, const char* key) {
  std::optional<element> v = Find(obj, key);
  if (!v) Fail(std::string("missing field '") + key + "'");
  return *v;
}

// A number; null reads as NaN, because JSON has no NaN and writers (bench/loop's JsonWriter) emit
// null for a non-finite value: a diverged trajectory must not make the whole trace unreadable.
double ToNumber(const element& v, const char* what) {
  double x = 0.0;
  switch (v.type()) {
    case element_type::NULL_VALUE: return std::numeric_limits<double>::quiet_NaN();
    case element_type::INT64:
    case element_type::UINT64:
    case element_type::DOUBLE:
      if (v.get_double().get(x) == simdjson::SUCCESS) return x;
      break;
    default: break;
  }
  Fail(std::string("'") + what + "' must be a number, not " + KindName(v));
}

double Number(const element& obj, const char* key) { return ToNumber(Require(obj, key), key); }

// A line's time: required and finite (lines are ordered by it).
double Time(const element& obj) {
  const double t = Number(obj, "t");
  if (!std::isfinite(t)) Fail("'t' must be a finite number");
  return t;
}

double NumberOr(const element& obj, const char* key, double fallback) {
  const std::optional<element> v = FindNonNull(obj, key);
  return v ? ToNumber(*v, key) : fallback;
}

// An exact signed 64-bit integer (an integral number spelled with a fraction or exponent counts).
bool ToInt64(const element& v, std::int64_t* out) {
  switch (v.type()) {
    case element_type::INT64: return v.get_int64().get(*out) == simdjson::SUCCESS;
    case element_type::UINT64: return false;  // above INT64_MAX
    case element_type::DOUBLE: {
      double x = 0.0;
      if (v.get_double().get(x) != simdjson::SUCCESS) return false;
      if (!std::isfinite(x) || std::floor(x) != x) return false;
      if (x < -9.2233720368547758e18 || x >= 9.2233720368547758e18) return false;
      *out = static_cast<std::int64_t>(x);
      return true;
    }
    default: return false;
  }
}

std::int64_t Int(const element& obj, const char* key, std::int64_t fallback) {
  const std::optional<element> v = FindNonNull(obj, key);
  if (!v) return fallback;
  std::int64_t x = 0;
  if (!ToInt64(*v, &x)) Fail(std::string("'") + key + "' must be an integer");
  return x;
}

std::string StringOr(const element& obj, const char* key, const std::string& fallback = {}) {
  const std::optional<element> v = FindNonNull(obj, key);
  if (!v) return fallback;
  std::string_view s;
  if (v->get_string().get(s) != simdjson::SUCCESS) Fail(std::string("'") + key + "' must be a string");
  return std::string(s);
}

simdjson::dom::array ArrayOf(const element& v, const char* what) {
  simdjson::dom::array a;
  if (v.get_array().get(a) != simdjson::SUCCESS)
    Fail(std::string("'") + what + "' must be an array, not " + KindName(v));
  return a;
}

simdjson::dom::object ObjectOf(const element& v, const char* message) {
  simdjson::dom::object o;
  if (v.get_object().get(o) != simdjson::SUCCESS) Fail(message);
  return o;
}

// A fixed-length numeric array (elements walked in order: DOM index access is linear).
template <int N>
Eigen::Matrix<double, N, 1> Vector(const element& v, const char* what) {
  const simdjson::dom::array a = ArrayOf(v, what);
  Eigen::Matrix<double, N, 1> out;
  int i = 0;
  for (const element x : a) {
    if (i < N) out[i] = ToNumber(x, what);
    ++i;
  }
  if (i != N)
    Fail(std::string("'") + what + "' must have " + std::to_string(N) + " numbers, has " +
         std::to_string(i));
  return out;
}

// The numbers of an array of any length.
std::vector<double> Numbers(const element& v, const char* what) {
  std::vector<double> out;
  for (const element x : ArrayOf(v, what)) out.push_back(ToNumber(x, what));
  return out;
}

Vec3 Vec3Field(const element& obj, const char* key) { return Vector<3>(Require(obj, key), key); }
Vec3 Vec3Or(const element& obj, const char* key, const Vec3& fallback) {
  const std::optional<element> v = FindNonNull(obj, key);
  return v ? Vec3(Vector<3>(*v, key)) : fallback;
}

void ParseHeader(const element& o, TraceHeader* h) {
  h->scenario = StringOr(o, "scenario");
  h->method = StringOr(o, "method");
  h->obstacles = static_cast<int>(Int(o, "obstacles", 0));
  h->trial = static_cast<int>(Int(o, "trial", 0));
  if (const std::optional<element> s = FindNonNull(o, "seed")) {
    std::int64_t signed_seed = 0;
    if (s->type() == element_type::UINT64) {
      if (s->get_uint64().get(h->seed) != simdjson::SUCCESS) Fail("'seed' must be an unsigned 64-bit integer");
    } else if (ToInt64(*s, &signed_seed) && signed_seed >= 0) {
      h->seed = static_cast<std::uint64_t>(signed_seed);
    } else {
      Fail("'seed' must be an unsigned 64-bit integer");
    }
  }
  const element arena = Require(o, "arena");
  ObjectOf(arena, "'arena' must be an object {lo, hi}");
  h->arena.lo = Vec3Field(arena, "lo");
  h->arena.hi = Vec3Field(arena, "hi");
  h->start = Vec3Or(o, "start", Vec3::Zero());
  h->goal = Vec3Or(o, "goal", Vec3::Zero());
  h->vehicle_radius_m = NumberOr(o, "vehicle_radius_m", h->vehicle_radius_m);
  h->vehicle_height_m = NumberOr(o, "vehicle_height_m", h->vehicle_height_m);
  h->sensing_range_m = NumberOr(o, "sensing_range_m", h->sensing_range_m);
  h->cylinders.clear();
  if (const std::optional<element> cyl = FindNonNull(o, "cylinders")) {
    for (const element c : ArrayOf(*cyl, "cylinders")) {
      ObjectOf(c, "every cylinder must be an object");
      CylinderDef d;
      d.center_xy = Vector<2>(Require(c, "center_xy"), "center_xy");
      d.radius_m = Number(c, "radius_m");
      d.height_m = NumberOr(c, "height_m", d.height_m);
      if (const std::optional<element> v = FindNonNull(c, "velocity_xy"))
        d.velocity_xy = Vector<2>(*v, "velocity_xy");
      h->cylinders.push_back(d);
    }
  }
}

void ParseState(const element& o, TraceState* s) {
  s->t_s = Time(o);
  s->p = Vec3Field(o, "p");
  s->v = Vec3Or(o, "v", Vec3::Zero());
  if (const std::optional<element> q = FindNonNull(o, "q")) {
    const Eigen::Vector4d wxyz = Vector<4>(*q, "q");
    s->q = Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    if (s->q.norm() > 0.0) s->q.normalize();
    else s->q = Quat::Identity();
  }
  if (const std::optional<element> r = FindNonNull(o, "rpm")) {
    const Eigen::Vector4d rpm = Vector<4>(*r, "rpm");
    for (int i = 0; i < 4; ++i) s->rpm[static_cast<std::size_t>(i)] = rpm[i];
  }
  s->ref = Vec3Or(o, "ref", s->p);
}

void ParseTracked(const element& o, TraceTracked* t) {
  t->t_s = Time(o);
  for (const element b : ArrayOf(Require(o, "boxes"), "boxes")) {
    ObjectOf(b, "every tracked box must be an object");
    TrackedObstacle box;
    box.id = static_cast<int>(Int(b, "id", -1));
    box.center = Vec3Field(b, "c");
    box.size = Vec3Field(b, "s");
    box.velocity = Vec3Or(b, "v", Vec3::Zero());
    t->boxes.push_back(box);
  }
}

void ParseCloud(const element& o, TraceCloud* c) {
  c->t_s = Time(o);
  const simdjson::dom::array pts = ArrayOf(Require(o, "points"), "points");
  for (const element p : pts) c->points.push_back(Vector<3>(p, "points").cast<float>());
  c->dynamic.assign(c->points.size(), 0);
  if (const std::optional<element> d = FindNonNull(o, "dynamic")) {
    std::size_t i = 0;
    for (const element f : ArrayOf(*d, "dynamic")) {
      bool b = false;
      const bool on = f.get_bool().get(b) == simdjson::SUCCESS ? b : ToNumber(f, "dynamic") != 0.0;
      if (i < c->dynamic.size()) c->dynamic[i] = on ? 1 : 0;
      ++i;
    }
    if (i != c->points.size())
      Fail("'dynamic' has " + std::to_string(i) + " entries for " + std::to_string(c->points.size()) +
           " points");
  }
}

void ParseMode(const element& o, TraceMode* m) {
  m->t_s = Time(o);
  m->from = StringOr(o, "from");
  m->to = StringOr(o, "to");
}

PiecewisePolynomial ParseTrajectory(const element& traj) {
  ObjectOf(traj, "'trajectory' must be an object {breaks, coeffs}");
  std::vector<double> breaks = Numbers(Require(traj, "breaks"), "breaks");
  std::vector<PiecewisePolynomial::Coeffs> coeffs;
  for (const element piece : ArrayOf(Require(traj, "coeffs"), "coeffs")) {
    std::vector<element> items;
    for (const element x : ArrayOf(piece, "coeffs")) items.push_back(x);
    PiecewisePolynomial::Coeffs c;
    if (items.size() == 3 && items[0].is_array()) {
      // Nested: three rows (x, y, z), lowest power first.
      std::array<std::vector<double>, 3> rows;
      for (std::size_t r = 0; r < 3; ++r) rows[r] = Numbers(items[r], "coeffs");
      const std::size_t n = rows[0].size();
      for (const auto& row : rows)
        if (row.size() != n || n == 0) Fail("'coeffs' rows of a piece must have equal, nonzero length");
      c.resize(3, static_cast<Eigen::Index>(n));
      for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < n; ++k)
          c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = rows[r][k];
    } else {
      // Flat, row-major 3 x (degree + 1), as results/SCHEMA.md writes it.
      if (items.empty() || items.size() % 3 != 0)
        Fail("a 'coeffs' piece must hold 3 x (degree + 1) numbers, has " + std::to_string(items.size()));
      const std::size_t n = items.size() / 3;
      c.resize(3, static_cast<Eigen::Index>(n));
      for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < n; ++k)
          c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = ToNumber(items[r * n + k], "coeffs");
    }
    coeffs.push_back(std::move(c));
  }
  if (coeffs.empty() && breaks.size() <= 1) return {};
  try {
    return PiecewisePolynomial(std::move(breaks), std::move(coeffs));
  } catch (const std::exception& e) {
    Fail(std::string("invalid trajectory: ") + e.what());
  }
}

HPolytope ParsePolytope(const element& o) {
  ObjectOf(o, "every corridor polytope must be an object {A, b, t0, t1}");
  std::vector<Eigen::Vector3d> rows;
  for (const element r : ArrayOf(Require(o, "A"), "A")) rows.push_back(Vector<3>(r, "A"));
  const std::vector<double> b = Numbers(Require(o, "b"), "b");
  if (rows.size() != b.size())
    Fail("polytope has " + std::to_string(rows.size()) + " rows in 'A' but " + std::to_string(b.size()) +
         " in 'b'");
  HPolytope poly;
  poly.A.resize(static_cast<Eigen::Index>(rows.size()), 3);
  poly.b.resize(static_cast<Eigen::Index>(b.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    poly.A.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    poly.b[static_cast<Eigen::Index>(i)] = b[i];
  }
  poly.t_begin_s = NumberOr(o, "t0", -std::numeric_limits<double>::infinity());
  poly.t_end_s = NumberOr(o, "t1", std::numeric_limits<double>::infinity());
  return poly;
}

void ParsePlan(const element& o, TracePlan* p) {
  p->t_s = Time(o);
  p->status = StringOr(o, "status");
  p->mode = StringOr(o, "mode");
  p->work = Int(o, "work", 0);
  p->message = StringOr(o, "message");
  if (const std::optional<element> traj = FindNonNull(o, "trajectory")) p->trajectory = ParseTrajectory(*traj);
  if (const std::optional<element> path = FindNonNull(o, "path")) {
    for (const element n : ArrayOf(*path, "path")) {
      const Eigen::Vector4d xyzt = Vector<4>(n, "path");
      p->path.push_back(PathNode{xyzt.head<3>(), xyzt[3]});
    }
  }
  if (const std::optional<element> cor = FindNonNull(o, "corridor")) {
    for (const element poly : ArrayOf(*cor, "corridor")) p->corridor.push_back(ParsePolytope(poly));
  }
}

std::string_view TrimRight(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
    s.remove_suffix(1);
  return s;
}

// The `outcome` members as text: strings unescaped, numbers in their source spelling (the DOM keeps
// only values, so this line is walked again with the on-demand API, whose raw tokens keep the text),
// anything else as its JSON text. The line was validated by the DOM parse already.
bool OutcomeMembers(simdjson::ondemand::parser* parser, simdjson::padded_string_view line,
                    std::vector<std::pair<std::string, std::string>>* out, std::string* error) {
  out->clear();
  simdjson::ondemand::document doc;
  simdjson::ondemand::object obj;
  if (auto e = parser->iterate(line).get(doc); e) return *error = simdjson::error_message(e), false;
  if (auto e = doc.get_object().get(obj); e) return *error = simdjson::error_message(e), false;
  for (auto field : obj) {
    std::string_view key;
    simdjson::ondemand::value value;
    simdjson::ondemand::json_type type;
    if (auto e = field.unescaped_key().get(key); e) return *error = simdjson::error_message(e), false;
    if (auto e = field.value().get(value); e) return *error = simdjson::error_message(e), false;
    if (auto e = value.type().get(type); e) return *error = simdjson::error_message(e), false;
    std::string_view text;
    simdjson::error_code e = simdjson::SUCCESS;
    switch (type) {
      case simdjson::ondemand::json_type::string: e = value.get_string().get(text); break;
      case simdjson::ondemand::json_type::array: {
        simdjson::ondemand::array a;
        e = value.get_array().get(a);
        if (!e) e = a.raw_json().get(text);
        break;
      }
      case simdjson::ondemand::json_type::object: {
        simdjson::ondemand::object o;
        e = value.get_object().get(o);
        if (!e) e = o.raw_json().get(text);
        break;
      }
      default: text = TrimRight(value.raw_json_token()); break;  // number, true/false, null
    }
    if (e) return *error = simdjson::error_message(e), false;
    if (key != "type") out->emplace_back(std::string(key), std::string(TrimRight(text)));
  }
  return true;
}

template <typename T>
void SortByTime(std::vector<T>* v) {
  std::stable_sort(v->begin(), v->end(), [](const T& a, const T& b) { return a.t_s < b.t_s; });
}

// A problem with one line: the 1-based column and the message.
struct LineProblem {
  int column = 1;
  std::string message;
};

// What the lines of one trace share: the padded text, the parsers and whether the header was seen.
class TraceLineParser {
 public:
  // One padded copy of the whole text: every line is parsed in place, the bytes after it (the next
  // lines, then simdjson's padding) serve as the padding simdjson reads past a document's end.
  TraceLineParser(std::string_view text, Trace* out)
      : padded_(text.empty() ? simdjson::padded_string() : simdjson::padded_string(text.data(), text.size())),
        capacity_(padded_.size() + simdjson::SIMDJSON_PADDING),
        out_(out) {}

  bool have_header() const { return have_header_; }

  // The non-blank line of `size` bytes at `line_pos` of the text, its first non-blank byte at
  // `first`, into the trace. nullopt when it is well formed.
  std::optional<LineProblem> Parse(std::size_t line_pos, std::size_t size, std::size_t first) {
    element obj;
    if (const simdjson::error_code e = parser_.parse(padded_.data() + line_pos, size, false).get(obj); e)
      return LineProblem{static_cast<int>(first) + 1, std::string("invalid JSON: ") + simdjson::error_message(e)};
    if (!obj.is_object()) return LineProblem{1, "a trace line must be a JSON object"};
    std::string_view kind;
    if (obj["type"].get_string().get(kind) != simdjson::SUCCESS)
      return LineProblem{1, "a trace line needs a string field 'type'"};
    try {
      return Record(kind, obj, line_pos, size);
    } catch (const FieldError& e) {
      return LineProblem{1, std::string(kind) + ": " + e.message};
    }
  }

 private:
  // One record by its `type` (the header first, once); unknown types are counted. Throws
  // FieldError on a bad field.
  std::optional<LineProblem> Record(std::string_view kind, const element& obj, std::size_t line_pos, std::size_t size) {
    if (!have_header_ && kind != "header")
      return LineProblem{1, "the first line must be the header, not '" + std::string(kind) + "'"};
    if (kind == "header") {
      if (have_header_) return LineProblem{1, "a second header line"};
      ParseHeader(obj, &out_->header);
      have_header_ = true;
    } else if (kind == "state") {
      out_->states.emplace_back();
      ParseState(obj, &out_->states.back());
    } else if (kind == "tracked") {
      out_->tracked.emplace_back();
      ParseTracked(obj, &out_->tracked.back());
    } else if (kind == "cloud") {
      out_->clouds.emplace_back();
      ParseCloud(obj, &out_->clouds.back());
    } else if (kind == "mode") {
      out_->modes.emplace_back();
      ParseMode(obj, &out_->modes.back());
    } else if (kind == "plan") {
      out_->plans.emplace_back();
      ParsePlan(obj, &out_->plans.back());
    } else if (kind == "outcome") {
      std::string why;
      const simdjson::padded_string_view view(padded_.data() + line_pos, size, capacity_ - line_pos);
      if (!OutcomeMembers(&outcome_parser_, view, &out_->outcome, &why)) return LineProblem{1, "outcome: " + why};
    } else {
      ++out_->unknown_lines;
    }
    return std::nullopt;
  }

  const simdjson::padded_string padded_;
  const std::size_t capacity_;
  simdjson::dom::parser parser_;  // reused across lines: its buffers grow to the longest line
  simdjson::ondemand::parser outcome_parser_;
  bool have_header_ = false;
  Trace* out_;
};

}  // namespace

bool ParseTrace(std::string_view text, std::string_view source, Trace* out, TraceError* error) {
  *out = Trace();
  out->source = std::string(source);
  TraceLineParser lines(text, out);
  int line_no = 0;
  std::size_t pos = 0;
  auto fail = [&](int column, const std::string& msg) {
    if (error) {
      error->source = std::string(source);
      error->line = line_no;
      error->column = column;
      error->message = msg;
    }
    return false;
  };
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, eol - pos);
    const std::size_t line_pos = pos;
    pos = eol + 1;
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    if (const std::optional<LineProblem> bad = lines.Parse(line_pos, line.size(), first))
      return fail(bad->column, bad->message);
  }
  if (!lines.have_header()) {
    line_no = std::max(line_no, 1);
    return fail(1, "no header line (empty trace)");
  }
  SortByTime(&out->states);
  SortByTime(&out->tracked);
  SortByTime(&out->clouds);
  SortByTime(&out->modes);
  SortByTime(&out->plans);
  return true;
}

bool ReadTrace(const std::string& path, Trace* out, TraceError* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = TraceError{path, 0, 0, "cannot open the trace file"};
    return false;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    if (error) *error = TraceError{path, 0, 0, "cannot read the trace file"};
    return false;
  }
  return ParseTrace(buf.str(), path, out, error);
}

namespace {

// Index one past the last element with t_s <= t (0 when none).
template <typename T>
std::size_t CountAtOrBefore(const std::vector<T>& v, double t_s) {
  return static_cast<std::size_t>(
      std::upper_bound(v.begin(), v.end(), t_s, [](double t, const T& x) { return t < x.t_s; }) -
      v.begin());
}

template <typename T>
const T* LatestAtOrBefore(const std::vector<T>& v, double t_s) {
  const std::size_t n = CountAtOrBefore(v, t_s);
  return n == 0 ? nullptr : &v[n - 1];
}

}  // namespace

TraceFrame FrameAt(const Trace& trace, double t_s) {
  TraceFrame f;
  f.t_s = t_s;
  const auto& states = trace.states;
  if (!states.empty()) {
    const std::size_t n = CountAtOrBefore(states, t_s);
    // Nearest of the last state at or before t and the first after it (ties go to the earlier).
    std::size_t best = n == 0 ? 0 : n - 1;
    if (n < states.size() && (n == 0 || states[n].t_s - t_s < t_s - states[n - 1].t_s)) best = n;
    f.state = &states[best];
    f.flown_path.reserve(n);
    for (std::size_t i = 0; i < n; ++i) f.flown_path.push_back(states[i].p);
  }
  const std::size_t np = CountAtOrBefore(trace.plans, t_s);
  for (std::size_t i = np; i-- > 0;) {
    const TracePlan& p = trace.plans[i];
    if (!f.active_plan && !p.trajectory.empty()) f.active_plan = &p;
    if (!f.corridor_plan && !p.corridor.empty()) f.corridor_plan = &p;
    if (!f.path_plan && !p.path.empty()) f.path_plan = &p;
    if (f.active_plan && f.corridor_plan && f.path_plan) break;
  }
  f.cloud = LatestAtOrBefore(trace.clouds, t_s);
  f.tracked = LatestAtOrBefore(trace.tracked, t_s);
  if (const TraceMode* m = LatestAtOrBefore(trace.modes, t_s)) f.mode = m->to;
  return f;
}

}  // namespace spot::trace
