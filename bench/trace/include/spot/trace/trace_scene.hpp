// From a trace to pictures: the Scene the renderer draws at time t (obstacles from the header's
// closed-form motion, the nearest vehicle state, the latest plan, corridor and cloud), and the
// batch behind `spotsim render` (frame times, file names, exit codes). Built only with spot::render.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "spot/render/clip_overlay.hpp"
#include "spot/render/gif.hpp"
#include "spot/render/renderer.hpp"
#include "spot/render/scene.hpp"
#include "spot/trace/trace_reader.hpp"

namespace spot::trace {

// The scene at frame.t_s. Cylinders are placed with CylinderCenterAt (spot/world/world_def.hpp)
// and flagged in sensing range when their surface is within header.sensing_range_m of the vehicle
// (horizontally); everything else is copied from the frame.
render::Scene BuildScene(const Trace& trace, const TraceFrame& frame);

// What `spotsim render` was asked for.
struct RenderFramesRequest {
  // Trace file (JSONL, results/SCHEMA.md).
  std::string trace_path;
  // One frame at this time [s] ...
  std::optional<double> at_s;
  // ... or one every this many seconds from 0 to the trace's end [s]. Neither: the last instant.
  std::optional<double> every_s;
  // Views to draw (each frame in each view).
  std::vector<render::View> views{render::View::kTop};
  // Output folder (created when missing).
  std::string out_dir;
  // Sizes, colours (width_px/height_px are the output size).
  render::RenderOptions options;
  // Refuse to write more frames than this per view (a typo in --every should not fill the disk).
  int max_frames = 20000;
};

// The frame times of a request over a trace lasting t_end_s; false with *error when the request is
// malformed (negative or non-finite time, both at and every, too many frames).
bool FrameTimes(const RenderFramesRequest& request, double t_end_s, std::vector<double>* times,
                std::string* error);

// "frame_<view>_<time>.png" with the time zero-padded to millisecond precision (sorts by time):
// frame_top_00012.500.png.
std::string FrameFileName(render::View view, double t_s);

// Run a request: read the trace, render every frame, write the PNGs. Returns the exit code of the
// CLI contract: 0 done, 2 bad input (unreadable trace, bad times or sizes, unusable out dir; the
// message, "spotsim: error: ..." or "FILE:LINE:COL: error: ...", goes to err), 1 internal failure
// (GL context, PNG writing). Progress lines ("wrote PATH") go to log.
int RenderTraceFrames(const RenderFramesRequest& request, std::ostream& log, std::ostream& err);

// ---- Animated clips (`spotsim render --clip OUT.gif`) ----

// What `spotsim render --clip` was asked for.
struct ClipRequest {
  std::string trace_path;
  // The GIF to write (its folder is created; written to OUT.tmp and renamed, so a failure leaves
  // nothing behind).
  std::string out_path;
  // The time window: [from, to] (defaults 0 and the trace's end; `to` beyond the end is clamped),
  // or the last `last_s` seconds of the trace; last excludes from/to.
  std::optional<double> from_s, to_s, last_s;
  // Frames per second of sim time (the clip plays in real time), within (0, 50].
  double fps = 10.0;
  render::View view = render::View::kTop;
  // Sizes and colours (width_px x height_px is the clip's size).
  render::RenderOptions options;
  // Refuse more frames than this.
  int max_frames = 5000;
};

// The clip's frame times over a trace lasting t_end_s: n = round((t1 - t0) fps) + 1 frames evenly
// spaced from t0 to t1 inclusive (one frame when t0 = t1). False with *error for a malformed
// request (from after to, from after the trace's end, last with from/to, bad fps, too many frames).
bool ClipTimes(const ClipRequest& request, double t_end_s, std::vector<double>* times, std::string* error);

// The trial-wide overlay of a trace: its mode spans over [0, t_end], and, when the outcome record
// says collision, the collision instant (flight_time_s) and the contact point: the point of the
// obstacle's surface nearest the vehicle (dynamic/static: the nearest cylinder at that instant,
// at the vehicle's height; ground: below the vehicle at z = 0), else the vehicle's position.
render::ClipTimeline BuildTimeline(const Trace& trace);

// Render one frame of a clip: the scene at t, the time bar, and the collision mark when t is at
// or after the collision instant (within half a frame, `frame_dt_s`). The mark sits at the
// contact point projected by MakeCamera(scene, view, options).
render::RenderStatus RenderClipFrame(const Trace& trace, const render::ClipTimeline& timeline, double t_s,
                                     double frame_dt_s, render::View view, const render::RenderOptions& options,
                                     render::Renderer* renderer, render::Image* out, std::string* message);

// Render the frames at `times` and write them as a looping GIF at `fps` (atomically: path.tmp,
// then rename). Returns 0, or 1 with *error on an internal failure.
int WriteClip(const Trace& trace, const std::vector<double>& times, double fps, render::View view,
              const render::RenderOptions& options, render::Renderer* renderer, const std::string& path,
              std::string* error);

// Run a clip request: the CLI contract's exit codes (0, 2 bad input with nothing written, 1).
int RenderTraceClip(const ClipRequest& request, std::ostream& log, std::ostream& err);

}  // namespace spot::trace
