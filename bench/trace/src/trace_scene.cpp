#include "spot/trace/trace_scene.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "spot/core/world_def.hpp"
#include "spot/render/image.hpp"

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
    err << "spotsim: error: --width and --height must be within 1..8192 pixels\n";
    return kBadInput;
  }
  if (request.views.empty()) {
    err << "spotsim: error: no view to render\n";
    return kBadInput;
  }
  if (request.out_dir.empty()) {
    err << "spotsim: error: --out is required\n";
    return kBadInput;
  }
  if (request.trace_path.empty()) {
    err << "spotsim: error: --trace is required\n";
    return kBadInput;
  }
  Trace trace;
  TraceError terr;
  if (!ReadTrace(request.trace_path, &trace, &terr)) {
    if (terr.line > 0) err << terr.to_string() << "\n";
    else err << "spotsim: error: " << terr.source << ": " << terr.message << "\n";
    return kBadInput;
  }
  std::vector<double> times;
  std::string why;
  if (!FrameTimes(request, trace.t_end_s(), &times, &why)) {
    err << "spotsim: error: " << why << "\n";
    return kBadInput;
  }
  // Checks done: only now touch the output folder.
  std::error_code ec;
  std::filesystem::create_directories(request.out_dir, ec);
  if (ec || !std::filesystem::is_directory(request.out_dir)) {
    err << "spotsim: error: cannot create the output folder " << request.out_dir << ": "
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

}  // namespace spot::trace
