#include "spot/trace/trace_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "spot/trace/json.hpp"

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

std::string TraceError::to_string() const {
  std::ostringstream os;
  os << source << ':' << line << ':' << column << ": error: " << message;
  return os.str();
}

namespace {

// A semantic error inside one line (a missing or mistyped field). Thrown only inside this file and
// caught by ParseTrace, which turns it into a TraceError: the public API never throws.
struct FieldError {
  std::string message;
};

[[noreturn]] void Fail(const std::string& msg) { throw FieldError{msg}; }

const JsonValue& Require(const JsonValue& obj, const char* key) {
  const JsonValue* v = obj.find(key);
  if (!v) Fail(std::string("missing field '") + key + "'");
  return *v;
}

// A number; null reads as NaN, because JSON has no NaN and writers (bench/loop's JsonWriter) emit
// null for a non-finite value: a diverged trajectory must not make the whole trace unreadable.
double ToNumber(const JsonValue& v, const char* what) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) Fail(std::string("'") + what + "' must be a number, not " + to_string(v.type()));
  return v.as_number();
}

double Number(const JsonValue& obj, const char* key) { return ToNumber(Require(obj, key), key); }

// A line's time: required and finite (lines are ordered by it).
double Time(const JsonValue& obj) {
  const double t = Number(obj, "t");
  if (!std::isfinite(t)) Fail("'t' must be a finite number");
  return t;
}

double NumberOr(const JsonValue& obj, const char* key, double fallback) {
  const JsonValue* v = obj.find(key);
  if (!v || v->is_null()) return fallback;
  return ToNumber(*v, key);
}

std::int64_t Int(const JsonValue& obj, const char* key, std::int64_t fallback) {
  const JsonValue* v = obj.find(key);
  if (!v || v->is_null()) return fallback;
  std::int64_t x = 0;
  if (!v->to_int64(&x)) Fail(std::string("'") + key + "' must be an integer");
  return x;
}

std::string StringOr(const JsonValue& obj, const char* key, const std::string& fallback = {}) {
  const JsonValue* v = obj.find(key);
  if (!v || v->is_null()) return fallback;
  if (!v->is_string()) Fail(std::string("'") + key + "' must be a string");
  return v->as_string();
}

const JsonValue& ArrayOf(const JsonValue& v, const char* what) {
  if (!v.is_array()) Fail(std::string("'") + what + "' must be an array, not " + to_string(v.type()));
  return v;
}

// A fixed-length numeric array.
template <int N>
Eigen::Matrix<double, N, 1> Vector(const JsonValue& v, const char* what) {
  ArrayOf(v, what);
  if (v.size() != static_cast<std::size_t>(N))
    Fail(std::string("'") + what + "' must have " + std::to_string(N) + " numbers, has " +
         std::to_string(v.size()));
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = ToNumber(v[static_cast<std::size_t>(i)], what);
  return out;
}

Vec3 Vec3Field(const JsonValue& obj, const char* key) { return Vector<3>(Require(obj, key), key); }
Vec3 Vec3Or(const JsonValue& obj, const char* key, const Vec3& fallback) {
  const JsonValue* v = obj.find(key);
  if (!v || v->is_null()) return fallback;
  return Vector<3>(*v, key);
}

void ParseHeader(const JsonValue& o, TraceHeader* h) {
  h->scenario = StringOr(o, "scenario");
  h->method = StringOr(o, "method");
  h->obstacles = static_cast<int>(Int(o, "obstacles", 0));
  h->trial = static_cast<int>(Int(o, "trial", 0));
  if (const JsonValue* s = o.find("seed"); s && !s->is_null()) {
    if (!s->to_uint64(&h->seed)) Fail("'seed' must be an unsigned 64-bit integer");
  }
  const JsonValue& arena = Require(o, "arena");
  if (!arena.is_object()) Fail("'arena' must be an object {lo, hi}");
  h->arena.lo = Vec3Field(arena, "lo");
  h->arena.hi = Vec3Field(arena, "hi");
  h->start = Vec3Or(o, "start", Vec3::Zero());
  h->goal = Vec3Or(o, "goal", Vec3::Zero());
  h->vehicle_radius_m = NumberOr(o, "vehicle_radius_m", h->vehicle_radius_m);
  h->vehicle_height_m = NumberOr(o, "vehicle_height_m", h->vehicle_height_m);
  h->sensing_range_m = NumberOr(o, "sensing_range_m", h->sensing_range_m);
  h->cylinders.clear();
  if (const JsonValue* cyl = o.find("cylinders"); cyl && !cyl->is_null()) {
    for (const JsonValue& c : ArrayOf(*cyl, "cylinders").items()) {
      if (!c.is_object()) Fail("every cylinder must be an object");
      CylinderDef d;
      d.center_xy = Vector<2>(Require(c, "center_xy"), "center_xy");
      d.radius_m = Number(c, "radius_m");
      d.height_m = NumberOr(c, "height_m", d.height_m);
      if (const JsonValue* v = c.find("velocity_xy"); v && !v->is_null())
        d.velocity_xy = Vector<2>(*v, "velocity_xy");
      h->cylinders.push_back(d);
    }
  }
}

void ParseState(const JsonValue& o, TraceState* s) {
  s->t_s = Time(o);
  s->p = Vec3Field(o, "p");
  s->v = Vec3Or(o, "v", Vec3::Zero());
  if (const JsonValue* q = o.find("q"); q && !q->is_null()) {
    const Eigen::Vector4d wxyz = Vector<4>(*q, "q");
    s->q = Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    if (s->q.norm() > 0.0) s->q.normalize();
    else s->q = Quat::Identity();
  }
  if (const JsonValue* r = o.find("rpm"); r && !r->is_null()) {
    const Eigen::Vector4d rpm = Vector<4>(*r, "rpm");
    for (int i = 0; i < 4; ++i) s->rpm[static_cast<std::size_t>(i)] = rpm[i];
  }
  s->ref = Vec3Or(o, "ref", s->p);
}

void ParseTracked(const JsonValue& o, TraceTracked* t) {
  t->t_s = Time(o);
  for (const JsonValue& b : ArrayOf(Require(o, "boxes"), "boxes").items()) {
    if (!b.is_object()) Fail("every tracked box must be an object");
    TrackedObstacle box;
    box.id = static_cast<int>(Int(b, "id", -1));
    box.center = Vec3Field(b, "c");
    box.size = Vec3Field(b, "s");
    box.velocity = Vec3Or(b, "v", Vec3::Zero());
    t->boxes.push_back(box);
  }
}

void ParseCloud(const JsonValue& o, TraceCloud* c) {
  c->t_s = Time(o);
  const JsonValue& pts = ArrayOf(Require(o, "points"), "points");
  c->points.reserve(pts.size());
  for (const JsonValue& p : pts.items()) c->points.push_back(Vector<3>(p, "points").cast<float>());
  c->dynamic.assign(c->points.size(), 0);
  if (const JsonValue* d = o.find("dynamic"); d && !d->is_null()) {
    ArrayOf(*d, "dynamic");
    if (d->size() != pts.size())
      Fail("'dynamic' has " + std::to_string(d->size()) + " entries for " +
           std::to_string(pts.size()) + " points");
    for (std::size_t i = 0; i < d->size(); ++i) {
      const JsonValue& f = (*d)[i];
      if (f.is_bool()) c->dynamic[i] = f.as_bool() ? 1 : 0;
      else c->dynamic[i] = ToNumber(f, "dynamic") != 0.0 ? 1 : 0;
    }
  }
}

void ParseMode(const JsonValue& o, TraceMode* m) {
  m->t_s = Time(o);
  m->from = StringOr(o, "from");
  m->to = StringOr(o, "to");
}

PiecewisePolynomial ParseTrajectory(const JsonValue& traj) {
  if (!traj.is_object()) Fail("'trajectory' must be an object {breaks, coeffs}");
  std::vector<double> breaks;
  for (const JsonValue& b : ArrayOf(Require(traj, "breaks"), "breaks").items())
    breaks.push_back(ToNumber(b, "breaks"));
  std::vector<PiecewisePolynomial::Coeffs> coeffs;
  for (const JsonValue& piece : ArrayOf(Require(traj, "coeffs"), "coeffs").items()) {
    ArrayOf(piece, "coeffs");
    PiecewisePolynomial::Coeffs c;
    if (piece.size() == 3 && piece[0].is_array()) {
      // Nested: three rows (x, y, z), lowest power first.
      const std::size_t n = piece[0].size();
      c.resize(3, static_cast<Eigen::Index>(n));
      for (std::size_t r = 0; r < 3; ++r) {
        const JsonValue& row = ArrayOf(piece[r], "coeffs");
        if (row.size() != n || n == 0) Fail("'coeffs' rows of a piece must have equal, nonzero length");
        for (std::size_t k = 0; k < n; ++k)
          c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = ToNumber(row[k], "coeffs");
      }
    } else {
      // Flat, row-major 3 x (degree + 1), as results/SCHEMA.md writes it.
      if (piece.size() == 0 || piece.size() % 3 != 0)
        Fail("a 'coeffs' piece must hold 3 x (degree + 1) numbers, has " + std::to_string(piece.size()));
      const std::size_t n = piece.size() / 3;
      c.resize(3, static_cast<Eigen::Index>(n));
      for (std::size_t r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < n; ++k)
          c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
              ToNumber(piece[r * n + k], "coeffs");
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

HPolytope ParsePolytope(const JsonValue& o) {
  if (!o.is_object()) Fail("every corridor polytope must be an object {A, b, t0, t1}");
  const JsonValue& a = ArrayOf(Require(o, "A"), "A");
  const JsonValue& b = ArrayOf(Require(o, "b"), "b");
  if (a.size() != b.size())
    Fail("polytope has " + std::to_string(a.size()) + " rows in 'A' but " + std::to_string(b.size()) +
         " in 'b'");
  HPolytope poly;
  poly.A.resize(static_cast<Eigen::Index>(a.size()), 3);
  poly.b.resize(static_cast<Eigen::Index>(b.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    poly.A.row(static_cast<Eigen::Index>(i)) = Vector<3>(a[i], "A").transpose();
    poly.b[static_cast<Eigen::Index>(i)] = ToNumber(b[i], "b");
  }
  poly.t_begin_s = NumberOr(o, "t0", -std::numeric_limits<double>::infinity());
  poly.t_end_s = NumberOr(o, "t1", std::numeric_limits<double>::infinity());
  return poly;
}

void ParsePlan(const JsonValue& o, TracePlan* p) {
  p->t_s = Time(o);
  p->status = StringOr(o, "status");
  p->mode = StringOr(o, "mode");
  p->work = Int(o, "work", 0);
  p->message = StringOr(o, "message");
  if (const JsonValue* traj = o.find("trajectory"); traj && !traj->is_null())
    p->trajectory = ParseTrajectory(*traj);
  if (const JsonValue* path = o.find("path"); path && !path->is_null()) {
    for (const JsonValue& n : ArrayOf(*path, "path").items()) {
      const Eigen::Vector4d xyzt = Vector<4>(n, "path");
      p->path.push_back(PathNode{xyzt.head<3>(), xyzt[3]});
    }
  }
  if (const JsonValue* cor = o.find("corridor"); cor && !cor->is_null()) {
    for (const JsonValue& poly : ArrayOf(*cor, "corridor").items())
      p->corridor.push_back(ParsePolytope(poly));
  }
}

std::string AsText(const JsonValue& v) {
  if (v.is_string()) return v.as_string();
  if (v.is_number() && !v.number_text().empty()) return v.number_text();
  return ToJson(v);
}

template <typename T>
void SortByTime(std::vector<T>* v) {
  std::stable_sort(v->begin(), v->end(), [](const T& a, const T& b) { return a.t_s < b.t_s; });
}

}  // namespace

bool ParseTrace(std::string_view text, std::string_view source, Trace* out, TraceError* error) {
  *out = Trace();
  out->source = std::string(source);
  JsonParseOptions options;
  options.allow_nonfinite = true;  // a failing trajectory may carry NaN; the reader shows it, not dies
  bool have_header = false;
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
    pos = eol + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    JsonValue obj;
    JsonError jerr;
    if (!ParseJson(line, &obj, &jerr, options)) return fail(jerr.column, jerr.message);
    if (!obj.is_object()) return fail(1, "a trace line must be a JSON object");
    const JsonValue* type = obj.find("type");
    if (!type || !type->is_string()) return fail(1, "a trace line needs a string field 'type'");
    const std::string& kind = type->as_string();
    try {
      if (!have_header && kind != "header") return fail(1, "the first line must be the header, not '" + kind + "'");
      if (kind == "header") {
        if (have_header) return fail(1, "a second header line");
        ParseHeader(obj, &out->header);
        have_header = true;
      } else if (kind == "state") {
        out->states.emplace_back();
        ParseState(obj, &out->states.back());
      } else if (kind == "tracked") {
        out->tracked.emplace_back();
        ParseTracked(obj, &out->tracked.back());
      } else if (kind == "cloud") {
        out->clouds.emplace_back();
        ParseCloud(obj, &out->clouds.back());
      } else if (kind == "mode") {
        out->modes.emplace_back();
        ParseMode(obj, &out->modes.back());
      } else if (kind == "plan") {
        out->plans.emplace_back();
        ParsePlan(obj, &out->plans.back());
      } else if (kind == "outcome") {
        out->outcome.clear();
        for (const JsonValue::Member& m : obj.members())
          if (m.first != "type") out->outcome.emplace_back(m.first, AsText(m.second));
      } else {
        ++out->unknown_lines;
      }
    } catch (const FieldError& e) {
      return fail(1, kind + ": " + e.message);
    }
  }
  if (!have_header) {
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
