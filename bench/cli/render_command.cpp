// CLI11 glue of `spotsim render`. Kept in its own file so spotsim.cpp needs one line to offer it,
// and so a build without the renderer (SPOT_BUILD_RENDER=OFF) still has the command, refusing.
#include "spot/cli/render_command.hpp"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>
#include <memory>
#include <string>

#ifdef SPOT_HAVE_RENDER
#include "spot/trace/trace_scene.hpp"
#endif

namespace spot::cli {

namespace {

// The flags as typed; checked in Run so every complaint reads "spotsim: error: ...".
struct RenderFlags {
  std::string trace, view = "top", out;
  double at_s = 0.0, every_s = 0.0;
  bool have_at = false, have_every = false;
  int width_px = 640, height_px = 480, supersample = 2;
  // --clip OUT.gif and its window (issue 15).
  std::string clip, size;
  double from_s = 0.0, to_s = 0.0, last_s = 0.0, fps = 10.0;
  bool have_from = false, have_to = false, have_last = false, have_size = false, have_wh = false;
};

// "WxH" -> sizes; false when malformed (unused without SPOT_HAVE_RENDER).
[[maybe_unused]] bool ParseSize(const std::string& s, int* w, int* h) {
  const std::size_t x = s.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= s.size() || s.size() > 11) return false;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (i != x && (s[i] < '0' || s[i] > '9')) return false;
  *w = std::stoi(s.substr(0, x));
  *h = std::stoi(s.substr(x + 1));
  return true;
}

int RunClip(const RenderFlags& f) {
#ifdef SPOT_HAVE_RENDER
  trace::ClipRequest req;
  req.trace_path = f.trace;
  req.out_path = f.clip;
  if (f.have_at || f.have_every) {
    std::cerr << "spotsim: error: --clip excludes --at and --every (use --from/--to or --last)\n";
    return 2;
  }
  if (!f.out.empty()) {
    std::cerr << "spotsim: error: --clip names the output file; --out is for PNG frames\n";
    return 2;
  }
  if (f.view == "top") req.view = render::View::kTop;
  else if (f.view == "chase") req.view = render::View::kChase;
  else {
    std::cerr << "spotsim: error: a clip has one view: --view top or chase, not '" << f.view << "'\n";
    return 2;
  }
  if (f.have_from) req.from_s = f.from_s;
  if (f.have_to) req.to_s = f.to_s;
  if (f.have_last) req.last_s = f.last_s;
  req.fps = f.fps;
  req.options.width_px = 480;
  req.options.height_px = 360;
  if (f.have_wh) {
    req.options.width_px = f.width_px;
    req.options.height_px = f.height_px;
  }
  if (f.have_size && !ParseSize(f.size, &req.options.width_px, &req.options.height_px)) {
    std::cerr << "spotsim: error: --size '" << f.size << "': expected WxH, e.g. 480x360\n";
    return 2;
  }
  if (f.supersample < 1 || f.supersample > 4) {
    std::cerr << "spotsim: error: --supersample must be within 1..4\n";
    return 2;
  }
  req.options.supersample = f.supersample;
  return trace::RenderTraceClip(req, std::cerr, std::cerr);
#else
  (void)f;
  std::cerr << "spotsim: error: this spotsim was built without the renderer (SPOT_BUILD_RENDER=OFF)\n";
  return 1;
#endif
}

int Run(const RenderFlags& f) {
  if (!f.clip.empty()) return RunClip(f);
  if (f.have_from || f.have_to || f.have_last || f.have_size) {
    std::cerr << "spotsim: error: --from, --to, --last and --size need --clip OUT.gif\n";
    return 2;
  }
  if (f.out.empty()) {
    std::cerr << "spotsim: error: --out is required (or --clip OUT.gif)\n";
    return 2;
  }
  if (!f.have_at && !f.have_every) {
    std::cerr << "spotsim: error: render needs --at T (one frame), --every S (frames from 0 to the end) or "
                 "--clip OUT.gif (an animation)\n";
    return 2;
  }
#ifdef SPOT_HAVE_RENDER
  trace::RenderFramesRequest req;
  req.trace_path = f.trace;
  if (f.have_at) req.at_s = f.at_s;
  if (f.have_every) req.every_s = f.every_s;
  req.out_dir = f.out;
  if (f.view == "top") {
    req.views = {render::View::kTop};
  } else if (f.view == "chase") {
    req.views = {render::View::kChase};
  } else if (f.view == "both") {
    req.views = {render::View::kTop, render::View::kChase};
  } else {
    std::cerr << "spotsim: error: --view must be top, chase or both, not '" << f.view << "'\n";
    return 2;
  }
  if (f.supersample < 1 || f.supersample > 4) {
    std::cerr << "spotsim: error: --supersample must be within 1..4\n";
    return 2;
  }
  req.options.width_px = f.width_px;
  req.options.height_px = f.height_px;
  req.options.supersample = f.supersample;
  return trace::RenderTraceFrames(req, std::cerr, std::cerr);
#else
  (void)f;
  std::cerr << "spotsim: error: this spotsim was built without the renderer (SPOT_BUILD_RENDER=OFF)\n";
  return 1;
#endif
}

}  // namespace

CLI::App* AddRenderCommand(CLI::App& app, int* exit_code) {
  // Owned by the callback, which lives as long as the App.
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* sub = app.add_subcommand("render", "draw PNG frames of a trace (top and/or chase view)");
  sub->add_option("--trace", flags->trace, "trace file DIR/traces/<method>-<obstacles>-<trial>.jsonl")
      ->required();
  CLI::Option* at = sub->add_option("--at", flags->at_s, "one frame at this sim time [s]")
                        ->check(CLI::NonNegativeNumber)
                        ->type_name("SECONDS");
  CLI::Option* every = sub->add_option("--every", flags->every_s, "one frame every S seconds from 0 to the end [s]")
                           ->check(CLI::PositiveNumber)
                           ->type_name("SECONDS")
                           ->excludes(at);
  sub->add_option("--view", flags->view, "top, chase or both (a clip: top or chase)")
      ->check(CLI::IsMember({"top", "chase", "both"}))
      ->capture_default_str();
  sub->add_option("--width", flags->width_px, "frame width [px]")->check(CLI::Range(1, 8192))->capture_default_str();
  sub->add_option("--height", flags->height_px, "frame height [px]")->check(CLI::Range(1, 8192))->capture_default_str();
  sub->add_option("--supersample", flags->supersample, "draw at K x size and box-filter down")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  sub->add_option("--out", flags->out, "output folder for frame_<view>_<time>.png");
  sub->add_option("--clip", flags->clip, "write an animated GIF of one view instead of PNG frames");
  CLI::Option* from = sub->add_option("--from", flags->from_s, "clip start [s] (default 0)");
  CLI::Option* to = sub->add_option("--to", flags->to_s, "clip end [s] (default: the trace's end)");
  CLI::Option* last = sub->add_option("--last", flags->last_s, "clip the last S seconds of the trace");
  sub->add_option("--fps", flags->fps, "clip frames per second of sim time (default 10)");
  CLI::Option* size = sub->add_option("--size", flags->size, "clip size WxH (default 480x360)");
  CLI::Option* width = sub->get_option("--width");
  CLI::Option* height = sub->get_option("--height");
  sub->callback([flags, exit_code, at, every, from, to, last, size, width, height] {
    flags->have_at = at->count() > 0;
    flags->have_every = every->count() > 0;
    flags->have_from = from->count() > 0;
    flags->have_to = to->count() > 0;
    flags->have_last = last->count() > 0;
    flags->have_size = size->count() > 0;
    flags->have_wh = width->count() > 0 || height->count() > 0;
    try {
      *exit_code = Run(*flags);
    } catch (const std::exception& e) {
      std::cerr << "spotsim: internal error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
  return sub;
}

}  // namespace spot::cli
