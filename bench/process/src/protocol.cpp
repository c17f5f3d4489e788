// nlohmann-json for both directions: replies are small, and its parse errors carry a byte position.
// Numbers are written with nlohmann's shortest round-trip form, so a request is the same text for
// the same trial on every machine.
#include "spot/process/protocol.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <string>

namespace spot::process {

namespace {

using nlohmann::json;

json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json StateJson(const State& s, bool with_time_and_jerk) {
  json j = {{"p", Vec(s.p)}, {"v", Vec(s.v)}, {"a", Vec(s.a)}};
  if (with_time_and_jerk) {
    j["t"] = s.t_s;
    j["j"] = Vec(s.j);
  }
  return j;
}

// A finite number at j[key] of an object; false with *error otherwise.
bool GetNumber(const json& j, const char* key, double* out, std::string* error, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) {
    *error = where + "'" + key + "' must be a number";
    return false;
  }
  *out = it->get<double>();
  if (!std::isfinite(*out)) {
    *error = where + "'" + key + "' is not finite";
    return false;
  }
  return true;
}

bool GetVec3(const json& j, Vec3* out, std::string* error, const std::string& what) {
  if (!j.is_array() || j.size() != 3) {
    *error = what + " must be an array of 3 numbers";
    return false;
  }
  for (int k = 0; k < 3; ++k) {
    if (!j[static_cast<std::size_t>(k)].is_number()) {
      *error = what + " must be an array of 3 numbers";
      return false;
    }
    (*out)[k] = j[static_cast<std::size_t>(k)].get<double>();
    if (!std::isfinite((*out)[k])) {
      *error = what + " has a non-finite number";
      return false;
    }
  }
  return true;
}

bool ParseMode(const std::string& name, PlannerMode* mode) {
  for (PlannerMode m : {PlannerMode::kIdle, PlannerMode::kInitial, PlannerMode::kIncremental, PlannerMode::kBackup,
                        PlannerMode::kHover, PlannerMode::kGoalReached}) {
    if (name == to_string(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

bool DecodePolynomial(const json& t, PiecewisePolynomial* out, std::string* error) {
  if (!t.is_object() || !t.contains("breaks") || !t.contains("coeffs") || !t["breaks"].is_array() ||
      !t["coeffs"].is_array()) {
    *error = "'trajectory' must be an object with arrays 'breaks' and 'coeffs'";
    return false;
  }
  const json& breaks = t["breaks"];
  const json& coeffs = t["coeffs"];
  if (breaks.size() < 2 || coeffs.size() + 1 != breaks.size()) {
    *error = "'trajectory' needs N + 1 breaks for N >= 1 pieces (got " + std::to_string(breaks.size()) +
             " breaks, " + std::to_string(coeffs.size()) + " pieces)";
    return false;
  }
  std::vector<double> b;
  b.reserve(breaks.size());
  for (const json& x : breaks) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      *error = "'trajectory.breaks' must hold finite numbers";
      return false;
    }
    b.push_back(x.get<double>());
    if (b.size() > 1 && !(b.back() > b[b.size() - 2])) {
      *error = "'trajectory.breaks' must increase strictly";
      return false;
    }
  }
  std::vector<PiecewisePolynomial::Coeffs> pieces;
  pieces.reserve(coeffs.size());
  std::size_t width = 0;
  for (std::size_t i = 0; i < coeffs.size(); ++i) {
    const json& row = coeffs[i];
    if (!row.is_array() || row.size() % 3 != 0 || row.size() < 6 || row.size() > 24) {
      *error = "'trajectory.coeffs[" + std::to_string(i) + "]' must hold 3 x (degree + 1) numbers, degree 1 to 7";
      return false;
    }
    if (i == 0) width = row.size();
    if (row.size() != width) {
      *error = "every piece of 'trajectory' must have the same degree";
      return false;
    }
    const auto cols = static_cast<Eigen::Index>(row.size() / 3);
    PiecewisePolynomial::Coeffs c(3, cols);
    for (Eigen::Index r = 0; r < 3; ++r) {
      for (Eigen::Index k = 0; k < cols; ++k) {
        const json& x = row[static_cast<std::size_t>(r * cols + k)];
        if (!x.is_number() || !std::isfinite(x.get<double>())) {
          *error = "'trajectory.coeffs[" + std::to_string(i) + "]' has a non-finite or non-numeric coefficient";
          return false;
        }
        c(r, k) = x.get<double>();
      }
    }
    pieces.push_back(std::move(c));
  }
  *out = PiecewisePolynomial(std::move(b), std::move(pieces));
  return true;
}

bool DecodeWaypoints(const json& w, const PlanRequest& request, PiecewisePolynomial* out, std::string* error) {
  if (!w.is_array() || w.size() < 2) {
    *error = "'waypoints' must be an array of at least 2 waypoints";
    return false;
  }
  std::vector<Waypoint> points;
  points.reserve(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string where = "waypoints[" + std::to_string(i) + "]";
    if (!w[i].is_object() || !w[i].contains("p") || !w[i].contains("v")) {
      *error = "'" + where + "' must be an object with 't', 'p' and 'v'";
      return false;
    }
    Waypoint p;
    if (!GetNumber(w[i], "t", &p.t_s, error, where + ": ") || !GetVec3(w[i]["p"], &p.p, error, "'" + where + ".p'") ||
        !GetVec3(w[i]["v"], &p.v, error, "'" + where + ".v'")) {
      return false;
    }
    if (!points.empty() && !(p.t_s > points.back().t_s)) {
      *error = "'waypoints' times must increase strictly";
      return false;
    }
    points.push_back(p);
  }
  *out = WaypointsToTrajectory(points, request.start.a);
  return true;
}

}  // namespace

std::string EncodeHello(const std::string& method, std::uint64_t seed, const std::string& options_json,
                        const ProcessContext& c) {
  json options = json::parse(options_json.empty() ? "{}" : options_json, nullptr, false);
  if (!options.is_object()) options = json::object();
  json hello = {
      {"type", "hello"},
      {"protocol", kProtocolVersion},
      {"method", method},
      {"seed", seed},
      {"options", options},
      {"context",
       {{"vehicle", {{"radius_m", c.vehicle_radius_m}, {"height_m", c.vehicle_height_m}}},
        {"sensor", {{"kind", c.sensor_kind}, {"range_m", c.sensing_range_m}, {"mount_height_m", c.sensor_mount_height_m}}},
        {"bounds", {{"lo", Vec(c.bounds.lo)}, {"hi", Vec(c.bounds.hi)}}},
        {"caps", {{"speed_mps", c.speed_cap_mps}, {"accel_mps2", c.accel_cap_mps2}}},
        {"period_s", c.period_s}}}};
  return hello.dump();
}

bool DecodeHelloReply(const std::string& line, HelloReply* reply, std::string* error) {
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "the hello reply is not a JSON object";
    return false;
  }
  if (!j.contains("type") || j["type"] != "hello") {
    *error = "expected a reply of type 'hello'";
    return false;
  }
  if (!j.contains("protocol") || !j["protocol"].is_number_integer()) {
    *error = "the hello reply has no integer 'protocol'";
    return false;
  }
  // Compared whole: narrowed to int first, 4294967297 would have read as protocol 1.
  const json& version = j["protocol"];
  const bool same = version.is_number_unsigned() ? version.get<std::uint64_t>() == std::uint64_t{kProtocolVersion}
                                                 : version.get<std::int64_t>() == std::int64_t{kProtocolVersion};
  if (!same) {
    *error = "protocol version mismatch: the planner speaks " + version.dump() + ", spotsim speaks " +
             std::to_string(kProtocolVersion);
    return false;
  }
  reply->protocol = kProtocolVersion;
  if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty()) {
    *error = "the hello reply has no 'name'";
    return false;
  }
  reply->name = j["name"].get<std::string>();
  reply->wants_cloud = false;
  if (j.contains("wants_cloud")) {
    if (!j["wants_cloud"].is_boolean()) {
      *error = "'wants_cloud' must be true or false";
      return false;
    }
    reply->wants_cloud = j["wants_cloud"].get<bool>();
  }
  return true;
}

std::string EncodePlan(const PlanRequest& r, bool with_cloud) {
  json obstacles = json::array();
  for (const TrackedObstacle& o : r.obstacles) {
    obstacles.push_back({{"id", o.id}, {"c", Vec(o.center)}, {"s", Vec(o.size)}, {"v", Vec(o.velocity)}});
  }
  json plan = {{"type", "plan"},
               {"t", r.t_now_s},
               {"latency_s", r.latency_s},
               {"measured", StateJson(r.measured, false)},
               {"start", StateJson(r.start, true)},
               {"goal", Vec(r.goal)},
               {"obstacles", std::move(obstacles)}};
  std::string text = plan.dump();
  if (!with_cloud) return text;
  // The cloud is spliced in as text: base64 needs no escaping, and a 3 000-point cloud would
  // otherwise be copied into the JSON value and scanned character by character on output.
  text.pop_back();  // the closing brace
  text += ",\"cloud\":{\"t\":";
  text += json(r.cloud.stamp_s).dump();
  text += ",\"n\":" + std::to_string(r.cloud.size()) + ",\"encoding\":\"f32le-base64\",\"p\":\"";
  text += EncodeF32Base64(r.cloud.points);
  text += "\",\"v\":\"";
  text += EncodeF32Base64(r.cloud.velocities);
  text += "\"}}";
  return text;
}

bool DecodePlanReply(const std::string& line, const PlanRequest& request, PlanResult* result, std::string* error) {
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = "the plan reply is not a JSON object";
    return false;
  }
  if (!j.contains("type") || j["type"] != "plan") {
    *error = "expected a reply of type 'plan'";
    return false;
  }
  if (!j.contains("status") || !j["status"].is_string()) {
    *error = "the plan reply has no 'status'";
    return false;
  }
  const std::string status = j["status"].get<std::string>();
  *result = PlanResult{};
  if (j.contains("message")) {
    if (!j["message"].is_string()) {
      *error = "'message' must be a string";
      return false;
    }
    result->message = j["message"].get<std::string>();
  }
  if (j.contains("modes")) {
    if (!j["modes"].is_array()) {
      *error = "'modes' must be an array of mode names";
      return false;
    }
    for (const json& m : j["modes"]) {
      PlannerMode mode{};
      if (!m.is_string() || !ParseMode(m.get<std::string>(), &mode)) {
        *error = "unknown mode " + m.dump() + " in 'modes'";
        return false;
      }
      result->mode_switches.push_back(mode);
      result->mode = mode;
    }
  }
  if (status == "keep") {
    result->status = PlanStatus::kKeepTrajectory;
    return true;
  }
  if (status == "no_path") {
    result->status = PlanStatus::kNoSolution;
    return true;
  }
  if (status == "error") {
    result->status = PlanStatus::kError;
    if (result->message.empty()) result->message = "the planner reported an error";
    return true;
  }
  if (status != "new_trajectory") {
    *error = "unknown status '" + status + "'";
    return false;
  }
  const bool has_poly = j.contains("trajectory");
  const bool has_waypoints = j.contains("waypoints");
  if (has_poly == has_waypoints) {
    *error = "a new_trajectory reply needs exactly one of 'trajectory' and 'waypoints'";
    return false;
  }
  PiecewisePolynomial trajectory;
  if (has_poly ? !DecodePolynomial(j["trajectory"], &trajectory, error)
               : !DecodeWaypoints(j["waypoints"], request, &trajectory, error)) {
    return false;
  }
  if (!trajectory.all_finite()) {
    *error = "the trajectory has a non-finite value";
    return false;
  }
  const double dt = trajectory.t_begin() - request.start.t_s;
  if (std::abs(dt) > 1e-6) {
    *error = "the trajectory starts at t = " + json(trajectory.t_begin()).dump() + " s, not at the start state's t = " +
             json(request.start.t_s).dump() + " s" + (dt < 0.0 ? " (in the past)" : "");
    return false;
  }
  const double dp = (trajectory.position(trajectory.t_begin()) - request.start.p).norm();
  if (!(dp <= 1e-3)) {
    *error = "the trajectory starts " + json(dp).dump() + " m away from the start state's position";
    return false;
  }
  result->status = PlanStatus::kNewTrajectory;
  result->trajectory = std::move(trajectory);
  return true;
}

std::string EncodeBye() { return json{{"type", "bye"}}.dump(); }

PiecewisePolynomial WaypointsToTrajectory(const std::vector<Waypoint>& w, const Vec3& a_start) {
  if (w.size() < 2) return {};
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (!(w[i].t_s > w[i - 1].t_s)) return {};
  }
  std::vector<Vec3> accel(w.size(), Vec3::Zero());
  accel.front() = a_start;
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    accel[i] = (w[i + 1].v - w[i - 1].v) / (w[i + 1].t_s - w[i - 1].t_s);
  }
  std::vector<double> breaks;
  std::vector<PiecewisePolynomial::Coeffs> coeffs;
  breaks.push_back(w.front().t_s);
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    State a;
    a.t_s = w[i].t_s;
    a.p = w[i].p;
    a.v = w[i].v;
    a.a = accel[i];
    State b;
    b.t_s = w[i + 1].t_s;
    b.p = w[i + 1].p;
    b.v = w[i + 1].v;
    b.a = accel[i + 1];
    const PiecewisePolynomial piece = PiecewisePolynomial::QuinticBetween(a, b);
    breaks.push_back(b.t_s);
    coeffs.push_back(piece.coeffs().front());
  }
  return PiecewisePolynomial(std::move(breaks), std::move(coeffs));
}

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string EncodeF32Base64(const std::vector<Vec3>& points) {
  std::string bytes;
  bytes.reserve(points.size() * 12);
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(p[k]);
      std::uint32_t u = 0;
      std::memcpy(&u, &f, sizeof u);
      for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<char>((u >> (8 * b)) & 0xffu));  // little endian
    }
  }
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = bytes.size() - i < 3 ? bytes.size() - i : 3;
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    }
    for (std::size_t k = 0; k < 4; ++k) {
      out.push_back(k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 0x3fu] : '=');
    }
  }
  return out;
}

bool DecodeF32Base64(const std::string& text, std::vector<Vec3>* points) {
  if (text.size() % 4 != 0) return false;
  std::string bytes;
  bytes.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      const char* at = c == '=' ? nullptr : std::strchr(kAlphabet, c);
      if (c == '=') {
        if (i + 4 != text.size() || k < 2) return false;
        ++pad;
      } else if (at == nullptr || c == '\0' || pad > 0) {
        return false;
      }
      v = (v << 6) | (at != nullptr ? static_cast<std::uint32_t>(at - kAlphabet) : 0u);
    }
    for (int k = 0; k < 3 - pad; ++k) bytes.push_back(static_cast<char>((v >> (16 - 8 * k)) & 0xffu));
  }
  if (bytes.size() % 12 != 0) return false;
  points->clear();
  points->reserve(bytes.size() / 12);
  for (std::size_t i = 0; i < bytes.size(); i += 12) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      std::uint32_t u = 0;
      for (int b = 0; b < 4; ++b) u |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 4 * k + b])) << (8 * b);
      float f = 0.0f;
      std::memcpy(&f, &u, sizeof f);
      p[k] = f;
    }
    points->push_back(p);
  }
  return true;
}

}  // namespace spot::process
