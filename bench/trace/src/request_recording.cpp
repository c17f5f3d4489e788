// Request recordings (request_recording.hpp). The payload is a flat byte stream; the reader checks
// every length against the bytes left before it allocates, so a damaged file is an error, never a
// crash nor a huge allocation.
#include "spot/trace/request_recording.hpp"

#include <zlib.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <type_traits>

namespace spot::trace {
namespace {

constexpr char kMagic[8] = {'S', 'P', 'O', 'T', 'R', 'E', 'Q', 1};
// Largest payload a reader inflates (a recording is a few MB; this only bounds a damaged size).
constexpr std::uint64_t kMaxPayloadBytes = std::uint64_t{1} << 31;

class Writer {
 public:
  template <class T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* b = reinterpret_cast<const char*>(&v);
    out_.append(b, sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  void put_vec(const Vec3& v) {
    for (int i = 0; i < 3; ++i) put(v[i]);
  }
  // n doubles, byte plane by byte plane.
  void put_planes(const std::vector<double>& v) {
    put<std::uint64_t>(v.size());
    for (std::size_t plane = 0; plane < sizeof(double); ++plane) {
      for (double d : v) out_.push_back(reinterpret_cast<const char*>(&d)[plane]);
    }
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  template <class T>
  bool get(T* v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (in_.size() - pos_ < sizeof(T)) return fail();
    std::memcpy(v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_string(std::string* s) {
    std::uint64_t n = 0;
    if (!get(&n) || n > in_.size() - pos_) return fail();
    s->assign(in_, pos_, n);
    pos_ += n;
    return true;
  }
  bool get_vec(Vec3* v) { return get(&(*v)[0]) && get(&(*v)[1]) && get(&(*v)[2]); }
  // A count of items of at least `item_bytes` each (bounded by the bytes left).
  bool get_count(std::uint64_t item_bytes, std::uint64_t* n) {
    if (!get(n) || *n > (in_.size() - pos_) / item_bytes) return fail();
    return true;
  }
  bool get_planes(std::vector<double>* v) {
    std::uint64_t n = 0;
    if (!get_count(sizeof(double), &n)) return false;
    v->assign(n, 0.0);
    for (std::size_t plane = 0; plane < sizeof(double); ++plane) {
      for (std::uint64_t i = 0; i < n; ++i) reinterpret_cast<char*>(&(*v)[i])[plane] = in_[pos_ + i];
      pos_ += n;
    }
    return true;
  }
  bool at_end() const { return pos_ == in_.size(); }
  std::size_t pos() const { return pos_; }
  bool failed() const { return failed_; }

 private:
  bool fail() {
    failed_ = true;
    return false;
  }
  const std::string& in_;
  std::size_t pos_ = 0;
  bool failed_ = false;
};

void PutState(Writer& w, const State& s) {
  w.put(s.t_s);
  w.put_vec(s.p);
  w.put_vec(s.v);
  w.put_vec(s.a);
  w.put_vec(s.j);
  w.put(s.yaw_rad);
}
bool GetState(Reader& r, State* s) {
  return r.get(&s->t_s) && r.get_vec(&s->p) && r.get_vec(&s->v) && r.get_vec(&s->a) && r.get_vec(&s->j) &&
         r.get(&s->yaw_rad);
}

void PutAabb(Writer& w, const Aabb& b) {
  w.put_vec(b.lo);
  w.put_vec(b.hi);
}
bool GetAabb(Reader& r, Aabb* b) { return r.get_vec(&b->lo) && r.get_vec(&b->hi); }

void PutContext(Writer& w, const PlannerContext& c) {
  w.put(c.vehicle_radius_m);
  w.put(c.vehicle_height_m);
  w.put<std::int32_t>(c.sensor == PlannerContext::Sensor::kDepth ? 1 : 0);
  w.put(c.sensor_mount_height_m);
  w.put(c.sensing_range_m);
  w.put<std::int32_t>(c.lidar_horizontal_rays);
  w.put<std::int32_t>(c.lidar_vertical_rays);
  w.put(c.lidar_elevation_half_deg);
  w.put(c.depth_fov_h_deg);
  w.put(c.depth_fov_v_deg);
  PutAabb(w, c.bounds);
  w.put(c.goal_tolerance_m);
  w.put<std::uint8_t>(c.has_caps ? 1 : 0);
  w.put(c.max_speed_mps);
  w.put(c.max_accel_mps2);
}
bool GetContext(Reader& r, PlannerContext* c) {
  std::int32_t sensor = 0, h = 0, v = 0;
  std::uint8_t caps = 0;
  const bool ok = r.get(&c->vehicle_radius_m) && r.get(&c->vehicle_height_m) && r.get(&sensor) &&
                  r.get(&c->sensor_mount_height_m) && r.get(&c->sensing_range_m) && r.get(&h) && r.get(&v) &&
                  r.get(&c->lidar_elevation_half_deg) && r.get(&c->depth_fov_h_deg) && r.get(&c->depth_fov_v_deg) &&
                  GetAabb(r, &c->bounds) && r.get(&c->goal_tolerance_m) && r.get(&caps) && r.get(&c->max_speed_mps) &&
                  r.get(&c->max_accel_mps2);
  c->sensor = sensor == 1 ? PlannerContext::Sensor::kDepth : PlannerContext::Sensor::kLidar;
  c->lidar_horizontal_rays = h;
  c->lidar_vertical_rays = v;
  c->has_caps = caps != 0;
  return ok;
}

// A cloud as columns: stamp, x, y, z, vx, vy, vz (byte planes), labels.
void PutCloud(Writer& w, const PointCloud& c) {
  w.put(c.stamp_s);
  std::vector<double> col(c.size());
  for (const std::vector<Vec3>* vs : {&c.points, &c.velocities}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (std::size_t i = 0; i < c.size(); ++i) col[i] = (*vs)[i][axis];
      w.put_planes(col);
    }
  }
  w.put<std::uint64_t>(c.labels.size());
  for (std::int32_t l : c.labels) w.put(l);
}
bool GetCloud(Reader& r, PointCloud* c) {
  if (!r.get(&c->stamp_s)) return false;
  std::vector<double> col;
  std::size_t n = 0;
  for (std::vector<Vec3>* vs : {&c->points, &c->velocities}) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!r.get_planes(&col)) return false;
      if (vs == &c->points && axis == 0) {
        n = col.size();
        c->points.assign(n, Vec3::Zero());
        c->velocities.assign(n, Vec3::Zero());
      } else if (col.size() != n) {
        return false;
      }
      for (std::size_t i = 0; i < n; ++i) (*vs)[i][axis] = col[i];
    }
  }
  std::uint64_t labels = 0;
  if (!r.get_count(sizeof(std::int32_t), &labels) || labels != n) return false;
  c->labels.assign(n, 0);
  for (std::int32_t& l : c->labels) {
    if (!r.get(&l)) return false;
  }
  return true;
}

void PutTrajectory(Writer& w, const PiecewisePolynomial& p) {
  w.put_planes(p.breaks());
  w.put<std::int32_t>(p.degree());
  std::vector<double> coeffs;
  for (const PiecewisePolynomial::Coeffs& c : p.coeffs()) coeffs.insert(coeffs.end(), c.data(), c.data() + c.size());
  w.put_planes(coeffs);
}
bool GetTrajectory(Reader& r, PiecewisePolynomial* p) {
  std::vector<double> breaks, coeffs;
  std::int32_t degree = -1;
  if (!r.get_planes(&breaks) || !r.get(&degree) || !r.get_planes(&coeffs)) return false;
  if (breaks.empty()) {
    *p = PiecewisePolynomial();
    return coeffs.empty();
  }
  const std::size_t pieces = breaks.size() - 1;
  if (degree < 0 || degree > 64 || coeffs.size() != pieces * 3 * static_cast<std::size_t>(degree + 1)) return false;
  std::vector<PiecewisePolynomial::Coeffs> cs(pieces, PiecewisePolynomial::Coeffs(3, degree + 1));
  for (std::size_t k = 0; k < pieces; ++k)
    std::memcpy(cs[k].data(), coeffs.data() + k * 3 * (degree + 1), sizeof(double) * 3 * (degree + 1));
  *p = PiecewisePolynomial(std::move(breaks), std::move(cs));
  return true;
}

bool SameCloud(const PointCloud& a, const PointCloud& b) {
  return a.stamp_s == b.stamp_s && a.points == b.points && a.velocities == b.velocities && a.labels == b.labels;
}
bool SameTrajectory(const PiecewisePolynomial& a, const PiecewisePolynomial& b) {
  if (a.breaks() != b.breaks() || a.coeffs().size() != b.coeffs().size()) return false;
  for (std::size_t k = 0; k < a.coeffs().size(); ++k) {
    if (a.coeffs()[k].cols() != b.coeffs()[k].cols() || a.coeffs()[k] != b.coeffs()[k]) return false;
  }
  return true;
}

std::string Payload(const RequestRecording& rec) {
  // Distinct consecutive clouds and active trajectories, and each call's index into them.
  std::vector<const PointCloud*> clouds;
  std::vector<const PiecewisePolynomial*> actives;
  std::vector<std::uint32_t> cloud_of, active_of;
  for (const RecordedCall& call : rec.calls) {
    const PlanRequest& q = call.request;
    if (clouds.empty() || !SameCloud(*clouds.back(), q.cloud)) clouds.push_back(&q.cloud);
    if (actives.empty() || !SameTrajectory(*actives.back(), q.active)) actives.push_back(&q.active);
    cloud_of.push_back(static_cast<std::uint32_t>(clouds.size() - 1));
    active_of.push_back(static_cast<std::uint32_t>(actives.size() - 1));
  }
  Writer w;
  w.put_string(rec.scenario);
  w.put_string(rec.method);
  w.put<std::int32_t>(rec.obstacles);
  w.put<std::int32_t>(rec.trial);
  w.put(rec.trial_seed);
  w.put(rec.planner_seed);
  PutContext(w, rec.context);
  w.put<std::uint8_t>(rec.truncated ? 1 : 0);
  w.put<std::uint64_t>(clouds.size());
  for (const PointCloud* c : clouds) PutCloud(w, *c);
  w.put<std::uint64_t>(actives.size());
  for (const PiecewisePolynomial* p : actives) PutTrajectory(w, *p);
  w.put<std::uint64_t>(rec.calls.size());
  for (std::size_t i = 0; i < rec.calls.size(); ++i) {
    const RecordedCall& call = rec.calls[i];
    const PlanRequest& q = call.request;
    w.put(q.t_now_s);
    PutState(w, q.measured);
    PutState(w, q.start);
    w.put(q.latency_s);
    w.put_vec(q.goal);
    w.put(cloud_of[i]);
    w.put<std::uint64_t>(q.obstacles.size());
    for (const TrackedObstacle& o : q.obstacles) {
      w.put<std::int32_t>(o.id);
      w.put_vec(o.center);
      w.put_vec(o.size);
      w.put_vec(o.velocity);
    }
    PutAabb(w, q.bounds);
    w.put(q.sensing_range_m);
    w.put(active_of[i]);
    w.put<std::int32_t>(static_cast<std::int32_t>(call.status));
    w.put<std::int32_t>(static_cast<std::int32_t>(call.mode_after));
    w.put(call.work);
    w.put(call.wall_ms);
  }
  return std::move(w.bytes());
}

bool ParsePayload(const std::string& bytes, RequestRecording* rec, std::string* error) {
  Reader r(bytes);
  auto bad = [&](const char* what) {
    *error = std::string("damaged recording: ") + what + " (payload byte " + std::to_string(r.pos()) + ")";
    return false;
  };
  std::uint8_t truncated = 0;
  if (!r.get_string(&rec->scenario) || !r.get_string(&rec->method) || !r.get(&rec->obstacles) || !r.get(&rec->trial) ||
      !r.get(&rec->trial_seed) || !r.get(&rec->planner_seed) || !GetContext(r, &rec->context) || !r.get(&truncated))
    return bad("header");
  rec->truncated = truncated != 0;
  std::uint64_t n = 0;
  if (!r.get_count(8, &n)) return bad("cloud count");
  std::vector<PointCloud> clouds(n);
  for (PointCloud& c : clouds) {
    if (!GetCloud(r, &c)) return bad("cloud");
  }
  if (!r.get_count(8, &n)) return bad("trajectory count");
  std::vector<PiecewisePolynomial> actives(n);
  for (PiecewisePolynomial& p : actives) {
    if (!GetTrajectory(r, &p)) return bad("active trajectory");
  }
  if (!r.get_count(8, &n)) return bad("call count");
  rec->calls.assign(n, RecordedCall{});
  for (RecordedCall& call : rec->calls) {
    PlanRequest& q = call.request;
    std::uint32_t cloud = 0, active = 0;
    std::uint64_t boxes = 0;
    if (!r.get(&q.t_now_s) || !GetState(r, &q.measured) || !GetState(r, &q.start) || !r.get(&q.latency_s) ||
        !r.get_vec(&q.goal) || !r.get(&cloud) || cloud >= clouds.size() || !r.get_count(4 + 9 * 8, &boxes))
      return bad("call");
    q.cloud = clouds[cloud];
    q.obstacles.assign(boxes, TrackedObstacle{});
    for (TrackedObstacle& o : q.obstacles) {
      if (!r.get(&o.id) || !r.get_vec(&o.center) || !r.get_vec(&o.size) || !r.get_vec(&o.velocity))
        return bad("tracked box");
    }
    std::int32_t status = 0, mode = 0;
    if (!GetAabb(r, &q.bounds) || !r.get(&q.sensing_range_m) || !r.get(&active) || active >= actives.size() ||
        !r.get(&status) || !r.get(&mode) || !r.get(&call.work) || !r.get(&call.wall_ms))
      return bad("call");
    if (status < 0 || status > static_cast<int>(PlanStatus::kError) || mode < 0 ||
        mode > static_cast<int>(PlannerMode::kGoalReached))
      return bad("call status or mode");
    q.active = actives[active];
    call.status = static_cast<PlanStatus>(status);
    call.mode_after = static_cast<PlannerMode>(mode);
  }
  if (!r.at_end()) return bad("bytes after the last call");
  return true;
}

}  // namespace

std::string EncodeRequestRecording(const RequestRecording& recording) {
  const std::string payload = Payload(recording);
  uLongf packed_size = compressBound(payload.size());
  std::string packed(packed_size, '\0');
  compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, reinterpret_cast<const Bytef*>(payload.data()),
            payload.size(), Z_BEST_COMPRESSION);
  packed.resize(packed_size);
  std::string out(kMagic, sizeof(kMagic));
  const std::uint64_t raw = payload.size();
  out.append(reinterpret_cast<const char*>(&raw), sizeof(raw));
  return out + packed;
}

bool DecodeRequestRecording(const std::string& bytes, RequestRecording* out, std::string* error) {
  std::uint64_t raw = 0;
  if (bytes.size() < sizeof(kMagic) + sizeof(raw) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    *error = "not a request recording (no SPOTREQ version 1 magic)";
    return false;
  }
  std::memcpy(&raw, bytes.data() + sizeof(kMagic), sizeof(raw));
  if (raw > kMaxPayloadBytes) {
    *error = "damaged recording: payload size " + std::to_string(raw);
    return false;
  }
  std::string payload(raw, '\0');
  uLongf got = raw;
  const std::size_t head = sizeof(kMagic) + sizeof(raw);
  if (uncompress(reinterpret_cast<Bytef*>(payload.data()), &got, reinterpret_cast<const Bytef*>(bytes.data() + head),
                 bytes.size() - head) != Z_OK ||
      got != raw) {
    *error = "damaged recording: the compressed payload does not inflate to its size";
    return false;
  }
  *out = RequestRecording{};
  return ParsePayload(payload, out, error);
}

bool WriteRequestRecording(const std::string& path, const RequestRecording& recording, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << EncodeRequestRecording(recording);
  f.close();
  if (!f) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

bool ReadRequestRecording(const std::string& path, RequestRecording* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = path + ": cannot open";
    return false;
  }
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (!DecodeRequestRecording(bytes, out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace spot::trace
