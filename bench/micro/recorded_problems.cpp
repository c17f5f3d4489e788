// Text format of recorded problems (see the header) and the independent figures of a solve.
// Polytope time windows are not recorded: OptimizeInCorridor does not read them.
#include "recorded_problems.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace spot::bench_micro {
namespace {

void Num(std::string* out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), " %.17g", v);
  *out += buf;
}

void Vec(std::string* out, const Vec3& v) {
  for (int k = 0; k < 3; ++k) Num(out, v(k));
}

void StateLine(std::string* out, const char* tag, const State& s) {
  *out += tag;
  Num(out, s.t_s);
  Vec(out, s.p);
  Vec(out, s.v);
  Vec(out, s.a);
  Vec(out, s.j);
  *out += '\n';
}

// Reads one line's tokens after checking its tag.
class LineReader {
 public:
  explicit LineReader(const std::string& text) : in_(text) {}
  // Next line split at its tag; false at the end.
  bool Next(const std::string& tag, std::string* error) {
    std::string line;
    if (!std::getline(in_, line)) return Fail("unexpected end of file, expected '" + tag + "'", error);
    ++line_no_;
    fields_.clear();
    fields_.str(line);
    std::string got;
    fields_ >> got;
    if (got != tag) return Fail("expected '" + tag + "', got '" + got + "'", error);
    return true;
  }
  bool AtEnd() {
    in_ >> std::ws;
    return in_.peek() == std::char_traits<char>::eof();
  }
  template <class T>
  bool Read(T* v, std::string* error) {
    if (fields_ >> *v) return true;
    return Fail("malformed or missing number", error);
  }
  bool Read(Vec3* v, std::string* error) {
    for (int k = 0; k < 3; ++k)
      if (!Read(&(*v)(k), error)) return false;
    return true;
  }
  bool Read(State* s, std::string* error) {
    return Read(&s->t_s, error) && Read(&s->p, error) && Read(&s->v, error) && Read(&s->a, error) &&
           Read(&s->j, error);
  }
  bool Fail(const std::string& message, std::string* error) const {
    *error = std::to_string(line_no_) + ": " + message;
    return false;
  }
  int line_no() const { return line_no_; }

 private:
  std::istringstream in_;
  std::istringstream fields_;
  int line_no_ = 0;
};

bool ParseStatus(const std::string& s, TrajOptStatus* out) {
  for (TrajOptStatus st : {TrajOptStatus::kSuccess, TrajOptStatus::kInvalidInput, TrajOptStatus::kNoVertices,
                           TrajOptStatus::kInfeasibleStart, TrajOptStatus::kNumericalFailure, TrajOptStatus::kNoProgress})
    if (s == to_string(st)) {
      *out = st;
      return true;
    }
  return false;
}

bool ParseOne(LineReader& r, RecordedProblem* rp, std::string* error) {
  TrajOptProblem& p = rp->problem;
  TrajOptOptions& o = p.options;
  int pieces = 0;
  if (!r.Next("problem", error) || !r.Read(&rp->method, error) || !r.Read(&o.order, error) ||
      !r.Read(&pieces, error))
    return false;
  if (pieces < 1 || pieces > 1000) return r.Fail("piece count out of range", error);
  if (!r.Next("options", error)) return false;
  for (double* d : {&o.max_speed_mps, &o.max_accel_mps2, &o.max_jerk_mps3, &o.weight_energy, &o.weight_dynamics,
                    &o.weight_corridor, &o.smoothing})
    if (!r.Read(d, error)) return false;
  if (!r.Read(&o.quadrature_per_piece, error) || !r.Read(&o.lbfgs_memory, error) ||
      !r.Read(&o.relative_tolerance, error) || !r.Read(&o.max_evaluations, error) ||
      !r.Read(&o.stall_evaluations, error) || !r.Read(&o.stall_relative, error))
    return false;
  if (!r.Next("start", error) || !r.Read(&p.start, error)) return false;
  if (!r.Next("goal", error) || !r.Read(&p.goal, error)) return false;
  if (!r.Next("durations", error)) return false;
  p.durations_s.assign(static_cast<std::size_t>(pieces), 0.0);
  for (double& d : p.durations_s)
    if (!r.Read(&d, error)) return false;
  if (!r.Next("waypoints", error)) return false;
  p.initial_waypoints.assign(static_cast<std::size_t>(pieces - 1), Vec3::Zero());
  for (Vec3& w : p.initial_waypoints)
    if (!r.Read(&w, error)) return false;
  for (int i = 0; i < pieces; ++i) {
    int faces = 0;
    if (!r.Next("poly", error) || !r.Read(&faces, error)) return false;
    if (faces < 1 || faces > 10000) return r.Fail("face count out of range", error);
    HPolytope h;
    h.A.resize(faces, 3);
    h.b.resize(faces);
    for (int f = 0; f < faces; ++f)
      if (!r.Read(&h.A(f, 0), error) || !r.Read(&h.A(f, 1), error) || !r.Read(&h.A(f, 2), error) ||
          !r.Read(&h.b(f), error))
        return false;
    p.corridor.push_back(std::move(h));
  }
  std::string status;
  if (!r.Next("result", error) || !r.Read(&status, error) || !r.Read(&rp->recorded_evaluations, error) ||
      !r.Read(&rp->recorded_cost, error))
    return false;
  if (!ParseStatus(status, &rp->recorded_status)) return r.Fail("unknown status '" + status + "'", error);
  return r.Next("end", error);
}

}  // namespace

std::string FormatRecordedProblems(const std::vector<RecordedProblem>& problems) {
  std::string out = "spot-trajopt-problems 1\n";
  for (const RecordedProblem& rp : problems) {
    const TrajOptProblem& p = rp.problem;
    const TrajOptOptions& o = p.options;
    out += "problem " + rp.method + " " + std::to_string(o.order) + " " + std::to_string(p.corridor.size()) + "\n";
    out += "options";
    for (double d : {o.max_speed_mps, o.max_accel_mps2, o.max_jerk_mps3, o.weight_energy, o.weight_dynamics,
                     o.weight_corridor, o.smoothing})
      Num(&out, d);
    out += " " + std::to_string(o.quadrature_per_piece) + " " + std::to_string(o.lbfgs_memory);
    Num(&out, o.relative_tolerance);
    out += " " + std::to_string(o.max_evaluations) + " " + std::to_string(o.stall_evaluations);
    Num(&out, o.stall_relative);
    out += '\n';
    StateLine(&out, "start", p.start);
    StateLine(&out, "goal", p.goal);
    out += "durations";
    for (double d : p.durations_s) Num(&out, d);
    out += "\nwaypoints";
    for (const Vec3& w : p.initial_waypoints) Vec(&out, w);
    out += '\n';
    for (const HPolytope& h : p.corridor) {
      out += "poly " + std::to_string(h.num_faces());
      for (int f = 0; f < h.num_faces(); ++f) {
        Vec(&out, Vec3(h.A(f, 0), h.A(f, 1), h.A(f, 2)));
        Num(&out, h.b(f));
      }
      out += '\n';
    }
    out += std::string("result ") + to_string(rp.recorded_status) + " " + std::to_string(rp.recorded_evaluations);
    Num(&out, rp.recorded_cost);
    out += "\nend\n";
  }
  return out;
}

bool ParseRecordedProblems(const std::string& text, std::vector<RecordedProblem>* out, std::string* error) {
  out->clear();
  LineReader r(text);
  int version = 0;
  if (!r.Next("spot-trajopt-problems", error) || !r.Read(&version, error)) return false;
  if (version != 1) return r.Fail("unsupported version " + std::to_string(version), error);
  while (!r.AtEnd()) {
    RecordedProblem rp;
    if (!ParseOne(r, &rp, error)) return false;
    out->push_back(std::move(rp));
  }
  return true;
}

bool ReadRecordedProblems(const std::string& path, std::vector<RecordedProblem>* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot read";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  if (!ParseRecordedProblems(ss.str(), out, error)) {
    *error = path + ":" + *error;
    return false;
  }
  return true;
}

std::string RecordedProblemsPath(const std::string& source_dir) {
  return source_dir + "/bench/micro/data/trajopt_problems.txt";
}

SolveFigures MeasureSolve(const TrajOptProblem& problem, const TrajOptResult& result) {
  SolveFigures f;
  f.evaluations = result.evaluations;
  f.cost = result.cost;
  const PiecewisePolynomial& traj = result.trajectory;
  f.success = result.status == TrajOptStatus::kSuccess && !traj.empty();
  if (traj.empty()) return f;
  double viol = -std::numeric_limits<double>::infinity(), speed = 0.0, accel = 0.0;
  for (int i = 0; i < traj.num_pieces() && i < static_cast<int>(problem.corridor.size()); ++i) {
    const double t0 = traj.breaks()[i], t1 = traj.breaks()[i + 1];
    const int steps = std::max(1, static_cast<int>(std::ceil((t1 - t0) / 1e-3)));
    for (int k = 0; k <= steps; ++k) {
      // Inside the piece (its end belongs to the next piece in PiecewisePolynomial's lookup).
      const double t = std::min(t0 + (t1 - t0) * k / steps, t1 - 1e-12 * std::max(1.0, std::abs(t1)));
      viol = std::max(viol, problem.corridor[static_cast<std::size_t>(i)].max_violation(traj.position(t)));
      speed = std::max(speed, traj.velocity(t).norm());
      accel = std::max(accel, traj.acceleration(t).norm());
    }
  }
  f.corridor_violation_m = viol;
  f.speed_over_mps = std::max(0.0, speed - problem.options.max_speed_mps);
  f.accel_over_mps2 = std::max(0.0, accel - problem.options.max_accel_mps2);
  const double te = traj.t_end() - 1e-12 * std::max(1.0, std::abs(traj.t_end()));
  const double tb = traj.t_begin();
  f.max_boundary_error = std::max({(traj.position(tb) - problem.start.p).norm(),
                                   (traj.velocity(tb) - problem.start.v).norm(),
                                   (traj.acceleration(tb) - problem.start.a).norm(),
                                   (traj.position(te) - problem.goal.p).norm(),
                                   (traj.velocity(te) - problem.goal.v).norm(),
                                   (traj.acceleration(te) - problem.goal.a).norm()});
  return f;
}

}  // namespace spot::bench_micro
