// From a trace to pictures: the Scene the renderer draws at time t (obstacles from the header's
// closed-form motion, the nearest vehicle state, the latest plan, corridor and cloud), and the
// batch behind `spotsim render` (frame times, file names, exit codes). Built only with spot::render.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "spot/render/renderer.hpp"
#include "spot/render/scene.hpp"
#include "spot/trace/trace_reader.hpp"

namespace spot::trace {

// The scene at frame.t_s. Cylinders are placed with CylinderCenterAt (planner/core/world_def.hpp)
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

}  // namespace spot::trace
