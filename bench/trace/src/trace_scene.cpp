#include "spot/trace/trace_scene.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <filesystem>
#include <system_error>

#include "spot/render/image.hpp"
#include "spot/world/world_def.hpp"

namespace spot::trace {

render::Scene BuildScene(const Trace& trace, const TraceFrame& frame) {
  const TraceHeader& h = trace.header;
  render::Scene s;
  s.t_s = frame.t_s;
  s.arena = h.arena;
  s.start = h.start;
  s.goal = h.goal;
  if (frame.state && frame.state->p.allFinite()) {
    render::SceneVehicle v;
    v.p = frame.state->p;
    v.q = frame.state->q;
    v.v = frame.state->v;
    v.radius_m = h.vehicle_radius_m;
    v.height_m = h.vehicle_height_m;
    s.vehicle = v;
  }
  s.cylinders.reserve(h.cylinders.size());
  for (const CylinderDef& c : h.cylinders) {
    render::SceneCylinder sc;
    // Positions follow the same closed form the simulator integrates, so no obstacle lines needed.
    sc.center_xy = CylinderCenterAt(c, h.arena, frame.t_s);
    sc.radius_m = c.radius_m;
    sc.height_m = c.height_m;
    if (s.vehicle) {
      const double gap = (s.vehicle->p.head<2>() - sc.center_xy).norm() - c.radius_m;
      sc.in_sensing_range = gap <= h.sensing_range_m;
    }
    s.cylinders.push_back(sc);
  }
  // Non-finite numbers (null in the trace) are dropped here: GL has no use for NaN vertices.
  for (const Vec3& p : frame.flown_path)
    if (p.allFinite()) s.flown_path.push_back(p);
  if (frame.active_plan) s.trajectory = frame.active_plan->trajectory;  // the renderer skips a NaN one
  if (frame.corridor_plan) s.corridor = frame.corridor_plan->corridor;
  if (frame.path_plan) {
    for (const PathNode& n : frame.path_plan->path)
      if (n.p.allFinite()) s.path.push_back(n);
  }
  if (frame.cloud) {
    s.cloud_points.reserve(frame.cloud->points.size());
    s.cloud_dynamic.reserve(frame.cloud->points.size());
    for (std::size_t i = 0; i < frame.cloud->points.size(); ++i) {
      if (!frame.cloud->points[i].allFinite()) continue;
      s.cloud_points.push_back(frame.cloud->points[i].cast<double>());
      s.cloud_dynamic.push_back(frame.cloud->dynamic[i]);
    }
  }
  if (frame.tracked) s.tracked = frame.tracked->boxes;
  return s;
}

bool FrameTimes(const RenderFramesRequest& request, double t_end_s, std::vector<double>* times,
                std::string* error) {
  times->clear();
  if (request.at_s && request.every_s) {
    *error = "--at and --every exclude each other";
    return false;
  }
  if (request.at_s) {
    if (!std::isfinite(*request.at_s) || *request.at_s < 0.0) {
      *error = "--at must be a time >= 0 s";
      return false;
    }
    times->push_back(*request.at_s);
    return true;
  }
  if (request.every_s) {
    const double dt = *request.every_s;
    if (!std::isfinite(dt) || !(dt > 0.0)) {
      *error = "--every must be a positive time step in seconds";
      return false;
    }
    // Count first (no accumulation drift: t_k = k dt), then refuse absurd counts.
    const double n = std::floor(t_end_s / dt + 1e-9) + 1.0;
    if (n > request.max_frames) {
      *error = "--every " + std::to_string(dt) + " would write " + std::to_string(static_cast<long long>(n)) +
               " frames per view (limit " + std::to_string(request.max_frames) + ")";
      return false;
    }
    for (int k = 0; k < static_cast<int>(n); ++k) times->push_back(k * dt);
    return true;
  }
  times->push_back(t_end_s);
  return true;
}

std::string FrameFileName(render::View view, double t_s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "frame_%s_%09.3f.png", render::to_string(view), t_s);
  return buf;
}

int RenderTraceFrames(const RenderFramesRequest& request, std::ostream& log, std::ostream& err) {
  constexpr int kOk = 0, kInternal = 1, kBadInput = 2;
  const render::RenderOptions& opt = request.options;
  if (opt.width_px < 1 || opt.height_px < 1 || opt.width_px > 8192 || opt.height_px > 8192) {
    err << FormatDiagnostic(FlagDiagnostic("", "--width and --height must be within 1..8192 pixels")) << "\n";
    return kBadInput;
  }
  if (request.views.empty()) {
    err << FormatDiagnostic(FlagDiagnostic("", "no view to render")) << "\n";
    return kBadInput;
  }
  if (request.out_dir.empty()) {
    err << FormatDiagnostic(FlagDiagnostic("", "--out is required")) << "\n";
    return kBadInput;
  }
  if (request.trace_path.empty()) {
    err << FormatDiagnostic(FlagDiagnostic("", "--trace is required")) << "\n";
    return kBadInput;
  }
  Trace trace;
  TraceError terr;
  if (!ReadTrace(request.trace_path, &trace, &terr)) {
    err << terr.to_string() << "\n";
    return kBadInput;
  }
  std::vector<double> times;
  std::string why;
  if (!FrameTimes(request, trace.t_end_s(), &times, &why)) {
    err << FormatDiagnostic(FlagDiagnostic("", why)) << "\n";
    return kBadInput;
  }
  // Checks done: only now touch the output folder.
  std::error_code ec;
  std::filesystem::create_directories(request.out_dir, ec);
  if (ec || !std::filesystem::is_directory(request.out_dir)) {
    err << FormatDiagnostic(FlagDiagnostic("--out", "cannot create the output folder " + request.out_dir)) << ": "
        << (ec ? ec.message() : std::string("not a directory")) << "\n";
    return kBadInput;
  }
  render::Renderer renderer;
  for (const double t : times) {
    const render::Scene scene = BuildScene(trace, FrameAt(trace, t));
    for (const render::View view : request.views) {
      render::Image img;
      std::string msg;
      const render::RenderStatus st = renderer.render(scene, view, opt, &img, &msg);
      if (st != render::RenderStatus::kOk) {
        err << "spotsim: internal error: rendering failed (" << render::to_string(st) << "): " << msg << "\n";
        return st == render::RenderStatus::kBadOptions ? kBadInput : kInternal;
      }
      const std::string path = (std::filesystem::path(request.out_dir) / FrameFileName(view, t)).string();
      if (!render::WritePng(path, img, &msg)) {
        err << "spotsim: internal error: " << msg << "\n";
        return kInternal;
      }
      log << "wrote " << path << "\n";
    }
  }
  return kOk;
}

bool ClipTimes(const ClipRequest& r, double t_end_s, std::vector<double>* times, std::string* error) {
  times->clear();
  auto finite_nonneg = [](const std::optional<double>& v) { return !v || (std::isfinite(*v) && *v >= 0.0); };
  if (!finite_nonneg(r.from_s) || !finite_nonneg(r.to_s) || !finite_nonneg(r.last_s)) {
    *error = "--from, --to and --last must be times >= 0 s";
    return false;
  }
  if (r.last_s && (r.from_s || r.to_s)) {
    *error = "--last excludes --from and --to";
    return false;
  }
  if (!std::isfinite(r.fps) || !(r.fps > 0.0) || r.fps > 50.0) {
    *error = "--fps must be within (0, 50] frames per second";
    return false;
  }
  double t0 = 0.0, t1 = t_end_s;
  if (r.last_s) {
    t0 = std::max(0.0, t_end_s - *r.last_s);
  } else {
    if (r.from_s) t0 = *r.from_s;
    if (r.to_s) t1 = std::min(*r.to_s, t_end_s);
    if (r.from_s && r.to_s && *r.from_s > *r.to_s) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "--from %g is after --to %g", *r.from_s, *r.to_s);
      *error = buf;
      return false;
    }
    if (t0 > t_end_s) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "--from %g is after the trace's end (%.3f s)", t0, t_end_s);
      *error = buf;
      return false;
    }
  }
  const double n_d = std::round((t1 - t0) * r.fps) + 1.0;
  if (n_d > r.max_frames) {
    *error = "the clip would have " + std::to_string(static_cast<long long>(n_d)) + " frames (limit " +
             std::to_string(r.max_frames) + "); shorten it or lower --fps";
    return false;
  }
  const int n = static_cast<int>(n_d);
  for (int k = 0; k < n; ++k) times->push_back(n == 1 ? t0 : t0 + (t1 - t0) * k / (n - 1));
  return true;
}

namespace {

const std::string* OutcomeField(const Trace& t, const std::string& key) {
  for (const auto& [k, v] : t.outcome)
    if (k == key) return &v;
  return nullptr;
}

}  // namespace

render::ClipTimeline BuildTimeline(const Trace& trace) {
  render::ClipTimeline tl;
  tl.t0_s = 0.0;
  tl.t1_s = std::max(trace.t_end_s(), 1e-3);
  for (std::size_t i = 0; i < trace.modes.size(); ++i) {
    render::ModeSpan s;
    s.t0_s = trace.modes[i].t_s;
    s.t1_s = i + 1 < trace.modes.size() ? trace.modes[i + 1].t_s : std::numeric_limits<double>::infinity();
    s.mode = render::ParseClipMode(trace.modes[i].to);
    tl.modes.push_back(s);
  }
  const std::string* outcome = OutcomeField(trace, "outcome");
  if (!outcome || *outcome != "collision") return tl;
  double t_c = trace.t_end_s();
  if (const std::string* ft = OutcomeField(trace, "flight_time_s")) {
    char* end = nullptr;
    const double v = std::strtod(ft->c_str(), &end);
    if (end != ft->c_str() && std::isfinite(v) && v >= 0.0 && v <= t_c + 1.0) t_c = std::min(v, t_c);
  }
  tl.collision_t_s = t_c;
  const TraceFrame f = FrameAt(trace, t_c);
  if (!f.state || !f.state->p.allFinite()) return tl;
  const Vec3 p = f.state->p;
  const std::string* with = OutcomeField(trace, "collision_with");
  Vec3 contact = p;
  if (with && *with == "ground") {
    contact = Vec3(p.x(), p.y(), 0.0);
  } else if (!trace.header.cylinders.empty()) {
    double best = std::numeric_limits<double>::infinity();
    for (const CylinderDef& c : trace.header.cylinders) {
      const Vec2 cxy = CylinderCenterAt(c, trace.header.arena, t_c);
      const Vec2 d = p.head<2>() - cxy;
      const double gap = d.norm() - c.radius_m;
      if (gap < best) {
        best = gap;
        const Vec2 dir = d.norm() > 1e-9 ? Vec2(d.normalized()) : Vec2(1.0, 0.0);
        const Vec2 q = cxy + c.radius_m * dir;
        contact = Vec3(q.x(), q.y(), std::min(p.z(), c.height_m));
      }
    }
  }
  tl.contact_p_world = contact;
  return tl;
}

render::RenderStatus RenderClipFrame(const Trace& trace, const render::ClipTimeline& tl, double t_s,
                                     double frame_dt_s, render::View view, const render::RenderOptions& options,
                                     render::Renderer* renderer, render::Image* out, std::string* message) {
  const render::Scene scene = BuildScene(trace, FrameAt(trace, t_s));
  const render::RenderStatus st = renderer->render(scene, view, options, out, message);
  if (st != render::RenderStatus::kOk) return st;
  render::DrawTimeBar(tl, t_s, out);
  if (tl.collision_t_s && tl.contact_p_world && t_s >= *tl.collision_t_s - 0.5 * frame_dt_s) {
    Vec2 px;
    const render::Camera cam = render::MakeCamera(scene, view, options);
    if (cam.project(*tl.contact_p_world, &px)) {
      render::DrawCollisionMarker(px, std::max(6, options.height_px / 28), out);
    }
  }
  return st;
}

int WriteClip(const Trace& trace, const std::vector<double>& times, double fps, render::View view,
              const render::RenderOptions& options, render::Renderer* renderer, const std::string& path,
              std::string* error) {
  const render::ClipTimeline tl = BuildTimeline(trace);
  std::vector<render::Image> frames;
  frames.reserve(times.size());
  for (const double t : times) {
    render::Image img;
    std::string msg;
    const render::RenderStatus st = RenderClipFrame(trace, tl, t, 1.0 / fps, view, options, renderer, &img, &msg);
    if (st != render::RenderStatus::kOk) {
      *error = std::string("rendering failed (") + render::to_string(st) + "): " + msg;
      return 1;
    }
    frames.push_back(std::move(img));
  }
  const render::GifPalette palette = render::MakeGifPalette(render::ClipPaletteColors(options));
  const int delay_cs = std::max(2, static_cast<int>(std::lround(100.0 / fps)));
  const std::string tmp = path + ".tmp";
  if (!render::WriteGif(tmp, frames, delay_cs, palette, error)) {
    std::remove(tmp.c_str());
    return 1;
  }
  std::error_code ec;
  // giflib creates files owner-only (0600); a clip is meant to be served and shared like a PNG.
  std::filesystem::permissions(tmp,
                               std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                   std::filesystem::perms::group_read | std::filesystem::perms::others_read,
                               ec);
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    *error = path + ": " + ec.message();
    return 1;
  }
  return 0;
}

int RenderTraceClip(const ClipRequest& request, std::ostream& log, std::ostream& err) {
  const render::RenderOptions& opt = request.options;
  if (opt.width_px < 16 || opt.height_px < 16 || opt.width_px > 4096 || opt.height_px > 4096) {
    err << FormatDiagnostic(FlagDiagnostic("", "the clip size must be within 16..4096 pixels per side")) << "\n";
    return 2;
  }
  if (request.out_path.empty()) {
    err << FormatDiagnostic(FlagDiagnostic("", "--clip needs an output file name")) << "\n";
    return 2;
  }
  if (request.trace_path.empty()) {
    err << FormatDiagnostic(FlagDiagnostic("", "--trace is required")) << "\n";
    return 2;
  }
  Trace trace;
  TraceError terr;
  if (!ReadTrace(request.trace_path, &trace, &terr)) {
    err << terr.to_string() << "\n";
    return 2;
  }
  std::vector<double> times;
  std::string why;
  if (!ClipTimes(request, trace.t_end_s(), &times, &why)) {
    err << FormatDiagnostic(FlagDiagnostic("", why)) << "\n";
    return 2;
  }
  const std::filesystem::path out(request.out_path);
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  if (ec) {
    err << FormatDiagnostic(FlagDiagnostic("--clip", "cannot create the folder of " + request.out_path + ": " + ec.message())) << "\n";
    return 2;
  }
  render::Renderer renderer;
  std::string e;
  if (WriteClip(trace, times, request.fps, request.view, opt, &renderer, request.out_path, &e) != 0) {
    err << "spotsim: internal error: " << e << "\n";
    return 1;
  }
  log << "wrote " << request.out_path << " (" << times.size() << " frames, " << opt.width_px << "x"
      << opt.height_px << ")\n";
  return 0;
}

}  // namespace spot::trace
