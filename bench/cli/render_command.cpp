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
};

int Run(const RenderFlags& f) {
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
  CLI::Option* at = sub->add_option("--at", flags->at_s, "one frame at this sim time [s]");
  CLI::Option* every =
      sub->add_option("--every", flags->every_s, "one frame every S seconds from 0 to the end [s]");
  sub->add_option("--view", flags->view, "top|chase|both (default top)");
  sub->add_option("--width", flags->width_px, "frame width [px] (default 640)");
  sub->add_option("--height", flags->height_px, "frame height [px] (default 480)");
  sub->add_option("--supersample", flags->supersample, "draw at K x size and box-filter down (default 2)");
  sub->add_option("--out", flags->out, "output folder for frame_<view>_<time>.png")->required();
  sub->callback([flags, exit_code, at, every] {
    flags->have_at = at->count() > 0;
    flags->have_every = every->count() > 0;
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
