// Cost of an animated clip (issue 15): a 10 s clip at 10 fps, 480 x 360 (101 frames) of the
// 30-obstacle demo scene with every obstacle and the vehicle moving, rendered, overlaid (time bar,
// collision mark) and GIF-encoded (fixed palette, frame differencing). One iteration = one clip.
#include <benchmark/benchmark.h>

#if __has_include("spot/render/gif.hpp")

#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "spot/render/clip_overlay.hpp"
#include "spot/render/demo_scene.hpp"
#include "spot/render/gif.hpp"
#include "spot/render/renderer.hpp"

namespace {

void ClipOfDemoScene(benchmark::State& state, spot::render::View view) {
  const spot::render::Scene base = spot::render::MakeDemoScene(30, 1);
  spot::render::RenderOptions options;
  options.width_px = 480;
  options.height_px = 360;
  spot::render::Renderer renderer;
  const spot::render::GifPalette palette = spot::render::MakeGifPalette(spot::render::ClipPaletteColors(options));
  spot::render::ClipTimeline tl;
  tl.t0_s = 0.0, tl.t1_s = 10.0;
  tl.modes = {{0.0, 4.0, spot::render::ClipMode::kInitial}, {4.0, 7.0, spot::render::ClipMode::kIncremental},
              {7.0, 10.0, spot::render::ClipMode::kBackup}};
  tl.collision_t_s = 10.0;
  const std::string path = "/tmp/spot_clip_bench_" + std::to_string(::getpid()) + ".gif";
  constexpr int kFrames = 101;
  for (auto _ : state) {
    std::vector<spot::render::Image> frames(kFrames);
    for (int k = 0; k < kFrames; ++k) {
      spot::render::Scene s = base;
      const double t = 0.1 * k;
      s.t_s = t;
      for (std::size_t i = 0; i < s.cylinders.size(); ++i)
        s.cylinders[i].center_xy += spot::Vec2(0.3 * t * ((i % 3) - 1.0), 0.2 * t * ((i % 2) ? 1.0 : -1.0));
      if (s.vehicle) s.vehicle->p.x() += 0.5 * t;
      renderer.render(s, view, options, &frames[static_cast<std::size_t>(k)]);
      spot::render::DrawTimeBar(tl, t, &frames[static_cast<std::size_t>(k)]);
      if (k == kFrames - 1) spot::render::DrawCollisionMarker(spot::Vec2(240, 180), 12, &frames.back());
    }
    std::string error;
    if (!spot::render::WriteGif(path, frames, 10, palette, &error)) state.SkipWithError(error.c_str());
  }
  std::remove(path.c_str());
  state.counters["cpu_s_per_frame"] =
      benchmark::Counter(static_cast<double>(kFrames) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Clip10s10fps480x360Top(benchmark::State& state) { ClipOfDemoScene(state, spot::render::View::kTop); }
BENCHMARK(BM_Clip10s10fps480x360Top)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(1);

void BM_Clip10s10fps480x360Chase(benchmark::State& state) { ClipOfDemoScene(state, spot::render::View::kChase); }
BENCHMARK(BM_Clip10s10fps480x360Chase)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->Iterations(1);

}  // namespace

#endif
